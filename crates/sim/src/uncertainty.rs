//! Opt-in uncertainty (docs/robustness.md): a noisy sensor, a wrong position estimate and wind.
//! Each model is seeded from the environment's seed, so flights stay deterministic whatever
//! the thread count; with every model off a flight draws no random number and is unchanged.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::error::SimError;
use crate::math::{Point, Vec2};

/// `[sensor_noise]`: errors of the range sensor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct SensorNoise {
    /// Gaussian error of each sensed cell's range (m).
    pub range_sigma_m: f64,
    /// Gaussian error of each sensed cell's bearing (degrees).
    pub bearing_sigma_deg: f64,
    /// Probability that a cell in view is not reported on a given update.
    pub miss_prob: f64,
    /// Probability that a free cell in view is reported as an obstacle on a given update.
    pub false_prob: f64,
    /// Sensor updates per second (default: every control step).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rate_hz: Option<f64>,
}

/// `[position_noise]`: what the planner believes its position is (GPS-like). The truth still
/// decides collisions.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct PositionNoise {
    /// White Gaussian error per axis on every step (m).
    pub sigma_m: f64,
    /// Random-walk bias per axis (m per square root of second).
    pub bias_walk_m_per_sqrt_s: f64,
}

/// `[wind]`: a mean wind plus first-order Gauss-Markov gusts per axis; it drifts the ground
/// track, while the vehicle's limits apply to its motion through the air.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct Wind {
    /// Mean wind speed (m/s).
    pub mean_mps: f64,
    /// Direction the wind blows towards (degrees, counter-clockwise from +x).
    pub direction_deg: f64,
    /// Standard deviation of the gusts per axis (m/s).
    pub gust_sigma_mps: f64,
    /// Correlation time of the gusts (s).
    pub gust_tau_s: f64,
}

/// The uncertainty models of a flight (each off when `None`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Uncertainty {
    /// Sensor errors.
    pub sensor_noise: Option<SensorNoise>,
    /// Position errors.
    pub position_noise: Option<PositionNoise>,
    /// Wind.
    pub wind: Option<Wind>,
    /// How the memory believes the reports (`[memory]`; matters only for a noisy sensor or
    /// position: an exact sensor is never contradicted).
    pub memory: crate::MemoryConfig,
}

impl Uncertainty {
    /// Is any model on?
    pub fn any(&self) -> bool {
        self.sensor_noise.is_some() || self.position_noise.is_some() || self.wind.is_some()
    }

    /// Checks every level: sigmas non-negative, probabilities in [0, 1], rates and times
    /// positive; the message names the section and the key.
    ///
    /// ```
    /// use fuzzypilot_sim::{SensorNoise, Uncertainty};
    /// let u = Uncertainty { sensor_noise: Some(SensorNoise { miss_prob: 1.5, ..Default::default() }), ..Default::default() };
    /// assert_eq!(u.validate().unwrap_err().to_string(), "sensor_noise: miss_prob must be between 0 and 1, got 1.5");
    /// ```
    pub fn validate(&self) -> Result<(), SimError> {
        let inf = f64::INFINITY;
        if let Some(s) = &self.sensor_noise {
            crate::params::require_in_range(
                "sensor_noise",
                &[
                    ("range_sigma_m", s.range_sigma_m, inf),
                    ("bearing_sigma_deg", s.bearing_sigma_deg, inf),
                    ("miss_prob", s.miss_prob, 1.0),
                    ("false_prob", s.false_prob, 1.0),
                ],
            )?;
            if let Some(r) = s.rate_hz {
                crate::params::require_positive("sensor_noise", &[("rate_hz", r)])?;
            }
        }
        if let Some(p) = &self.position_noise {
            crate::params::require_in_range(
                "position_noise",
                &[
                    ("sigma_m", p.sigma_m, inf),
                    ("bias_walk_m_per_sqrt_s", p.bias_walk_m_per_sqrt_s, inf),
                ],
            )?;
        }
        if let Some(w) = &self.wind {
            crate::params::require_in_range(
                "wind",
                &[
                    ("mean_mps", w.mean_mps, inf),
                    ("gust_sigma_mps", w.gust_sigma_mps, inf),
                ],
            )?;
            if !w.direction_deg.is_finite() {
                return Err(SimError::Params(format!(
                    "wind: direction_deg must be a finite number, got {}",
                    w.direction_deg
                )));
            }
            if w.gust_sigma_mps > 0.0 {
                crate::params::require_positive("wind", &[("gust_tau_s", w.gust_tau_s)])?;
            }
        }
        self.memory.validate()
    }
}

/// A standard normal draw (Box-Muller; one of the pair is used, to keep draws easy to follow).
pub(crate) fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// A Poisson draw by inversion (for the small means of false detections).
pub(crate) fn poisson(rng: &mut ChaCha8Rng, lambda: f64) -> usize {
    if lambda <= 0.0 {
        return 0;
    }
    let (mut k, mut p, mut s) = (0usize, (-lambda).exp(), 0.0);
    s += p;
    let u: f64 = rng.random();
    while u > s && k < 100_000 {
        k += 1;
        p *= lambda / k as f64;
        s += p;
    }
    k
}

/// The running state of the models during one flight.
pub(crate) struct NoiseState {
    pub u: Uncertainty,
    rng: ChaCha8Rng,
    bias: Vec2,
    gust: Vec2,
    /// Control steps between sensor updates.
    pub sense_every: u64,
}

impl NoiseState {
    pub fn new(u: Uncertainty, seed: u64, dt: f64) -> NoiseState {
        let sense_every = u
            .sensor_noise
            .and_then(|s| s.rate_hz)
            .map_or(1, |r| ((1.0 / (r * dt)).round() as u64).max(1));
        NoiseState {
            u,
            // Its own stream: the environment's seed mixed with a constant.
            rng: ChaCha8Rng::seed_from_u64(seed ^ 0x05EE_D0F0_015E),
            bias: Vec2::zeros(),
            gust: Vec2::zeros(),
            sense_every,
        }
    }

    /// Where the planner believes it is (advances the bias walk by one step).
    pub fn believed(&mut self, truth: Point, dt: f64) -> Point {
        let Some(p) = self.u.position_noise else {
            return truth;
        };
        let walk = p.bias_walk_m_per_sqrt_s * dt.sqrt();
        self.bias += Vec2::new(normal(&mut self.rng), normal(&mut self.rng)) * walk;
        let white = Vec2::new(normal(&mut self.rng), normal(&mut self.rng)) * p.sigma_m;
        truth + self.bias + white
    }

    /// The wind over the next step (advances the gusts).
    pub fn wind(&mut self, dt: f64) -> Vec2 {
        let Some(w) = self.u.wind else {
            return Vec2::zeros();
        };
        if w.gust_sigma_mps > 0.0 {
            let a = (-dt / w.gust_tau_s).exp();
            let b = w.gust_sigma_mps * (1.0 - a * a).sqrt();
            self.gust = self.gust * a + Vec2::new(normal(&mut self.rng), normal(&mut self.rng)) * b;
        }
        let d = w.direction_deg.to_radians();
        Vec2::new(d.cos(), d.sin()) * w.mean_mps + self.gust
    }

    /// What the sensor reports of the true cells `seen` from `truth`, placed in the frame of
    /// `believed`: misses dropped, range and bearing perturbed, false detections added in the
    /// field of view.
    #[allow(clippy::too_many_arguments)]
    pub fn report(
        &mut self,
        seen: &[Point],
        truth: Point,
        believed: Point,
        heading: f64,
        r_s: f64,
        fov_half: f64,
        cell_m: f64,
        out: &mut Vec<Point>,
    ) {
        out.clear();
        let s = self.u.sensor_noise.unwrap_or_default();
        let exact = s.range_sigma_m == 0.0 && s.bearing_sigma_deg == 0.0 && truth == believed;
        for &p in seen {
            if s.miss_prob > 0.0 && self.rng.random::<f64>() < s.miss_prob {
                continue;
            }
            if exact {
                out.push(p);
                continue;
            }
            let v = p - truth;
            let mut r = v.norm();
            let mut b = v.y.atan2(v.x);
            if s.range_sigma_m > 0.0 {
                r = (r + s.range_sigma_m * normal(&mut self.rng)).max(0.0);
            }
            if s.bearing_sigma_deg > 0.0 {
                b += s.bearing_sigma_deg.to_radians() * normal(&mut self.rng);
            }
            out.push(believed + Vec2::new(b.cos(), b.sin()) * r);
        }
        if s.false_prob > 0.0 {
            // Cells of the sector in view, each reported falsely with `false_prob`.
            let cells = fov_half * r_s * r_s / (cell_m * cell_m);
            for _ in 0..poisson(&mut self.rng, s.false_prob * cells) {
                let r = r_s * self.rng.random::<f64>().sqrt();
                let a = heading + fov_half * (2.0 * self.rng.random::<f64>() - 1.0);
                out.push(believed + Vec2::new(a.cos(), a.sin()) * r);
            }
        }
    }
}

//! Vehicle and simulation parameters (paper Table 2), with the rulings of SPEC section 2.

use serde::{Deserialize, Serialize};

use crate::error::SimError;

/// UAV and simulation parameters. Names follow Table 2 of the paper; angles in degrees except
/// the turn-rate limit, which is in rad/s (the paper's "25 rpm" is 2.618 rad/s; its "2.618 °/s"
/// is a unit slip that would give a 219 m turn radius).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct UavParams {
    /// Sensing range r_s (m).
    pub r_s: f64,
    /// Safe distance r_f (m): obstacle redefinition joins known points closer than this.
    pub r_f: f64,
    /// Maximum speed (m/s).
    pub v_max: f64,
    /// Minimum speed (m/s).
    pub v_min: f64,
    /// Maximum |acceleration| (m/s²).
    pub a_max: f64,
    /// Maximum |commanded heading change| per step (degrees); the bound of the FIS output.
    pub theta_max_deg: f64,
    /// Maximum |turn rate| (rad/s).
    pub omega_max: f64,
    /// Heading time constant τ_θ (s).
    pub tau_theta: f64,
    /// Speed time constant τ_v (s).
    pub tau_v: f64,
    /// Step T (s).
    pub dt: f64,
    /// Half-angle of the sensor's field of view (degrees; the paper's ±90°).
    pub fov_half_deg: f64,
}

impl Default for UavParams {
    fn default() -> Self {
        UavParams {
            r_s: 50.0,
            r_f: 25.0,
            v_max: 10.0,
            v_min: 3.0,
            a_max: 3.0,
            theta_max_deg: 30.0,
            omega_max: 25.0 * std::f64::consts::TAU / 60.0,
            tau_theta: 0.4,
            tau_v: 4.0,
            dt: 0.05,
            fov_half_deg: 90.0,
        }
    }
}

impl UavParams {
    /// Checks that the parameters describe a possible vehicle.
    ///
    /// ```
    /// use fuzzypilot_sim::UavParams;
    /// let p = UavParams { v_min: 12.0, ..UavParams::default() };
    /// assert_eq!(p.validate().unwrap_err().to_string(),
    ///            "uav: v_min (12) must not exceed v_max (10)");
    /// ```
    pub fn validate(&self) -> Result<(), SimError> {
        let named = [
            ("r_s", self.r_s),
            ("r_f", self.r_f),
            ("v_max", self.v_max),
            ("a_max", self.a_max),
            ("theta_max_deg", self.theta_max_deg),
            ("omega_max", self.omega_max),
            ("tau_theta", self.tau_theta),
            ("tau_v", self.tau_v),
            ("dt", self.dt),
            ("fov_half_deg", self.fov_half_deg),
        ];
        require_positive("uav", &named)?;
        if !self.v_min.is_finite() || self.v_min < 0.0 {
            return Err(SimError::Params(format!(
                "uav: v_min must be a non-negative number, got {}",
                self.v_min
            )));
        }
        if self.v_min > self.v_max {
            return Err(SimError::Params(format!(
                "uav: v_min ({}) must not exceed v_max ({})",
                self.v_min, self.v_max
            )));
        }
        if self.fov_half_deg > 180.0 {
            return Err(SimError::Params(format!(
                "uav: fov_half_deg must be at most 180, got {}",
                self.fov_half_deg
            )));
        }
        if self.theta_max_deg > 180.0 {
            return Err(SimError::Params(format!(
                "uav: theta_max_deg must be at most 180, got {}",
                self.theta_max_deg
            )));
        }
        self.check_honoured()
    }

    /// What the simulation can honour of the vehicle alone (docs/simulation.md, "What the
    /// simulation honours"): redefinition needs r_f within the sensor's reach, and a step at
    /// v_max may cover at most [`MAX_STEP_OF_RF`] of r_f.
    fn check_honoured(&self) -> Result<(), SimError> {
        if self.r_f > self.r_s {
            return Err(SimError::Params(format!(
                "uav: r_f ({}) must not exceed r_s ({}): redefinition joins cells within r_f of each other that the sensor sees together",
                self.r_f, self.r_s
            )));
        }
        let step = self.v_max * self.dt;
        let most = MAX_STEP_OF_RF * self.r_f;
        if step > most {
            return Err(SimError::Params(format!(
                "uav: dt ({}) moves the vehicle {step} m a step at v_max ({}); at most r_f / 4 = {most} m is honoured (dt <= {} s)",
                self.dt,
                self.v_max,
                most / self.v_max
            )));
        }
        Ok(())
    }

    /// What the simulation can honour of this vehicle in a world of `cell_m` cells, starting
    /// at `speed_mps`: cells at most r_f / 2 (so that a gap of r_f spans two cells and the
    /// redefinition's pairing window (1.5 cells, r_f] is not empty), and a start speed within
    /// [v_min, v_max] (the dynamics never leave that band, so a start outside it would be
    /// changed without a word). `section` prefixes the field names (`""` for a scenario,
    /// `"generator: "` for a study's generator).
    ///
    /// ```
    /// use fuzzypilot_sim::UavParams;
    /// let p = UavParams::default();
    /// assert_eq!(p.check_world("", 12.6, 6.5).unwrap_err().to_string(),
    ///            "world.cell_m (12.6) is too coarse for the sensor to resolve r_f (25): at most r_f / 2 = 12.5 m");
    /// assert!(p.check_world("", 12.5, 10.0).is_ok()); // both at their bounds
    /// assert_eq!(p.check_world("", 12.5, 10.5).unwrap_err().to_string(),
    ///            "start.speed_mps (10.5) must lie within [v_min, v_max] = [3, 10]");
    /// ```
    pub fn check_world(&self, section: &str, cell_m: f64, speed_mps: f64) -> Result<(), SimError> {
        let coarsest = MAX_CELL_OF_RF * self.r_f;
        if cell_m > coarsest {
            return Err(SimError::Params(format!(
                "{section}world.cell_m ({cell_m}) is too coarse for the sensor to resolve r_f ({}): at most r_f / 2 = {coarsest} m",
                self.r_f
            )));
        }
        if !(self.v_min..=self.v_max).contains(&speed_mps) {
            return Err(SimError::Params(format!(
                "{section}start.speed_mps ({speed_mps}) must lie within [v_min, v_max] = [{}, {}]",
                self.v_min, self.v_max
            )));
        }
        Ok(())
    }
}

/// The longest step the simulation honours, as a fraction of r_f: the vehicle decides at
/// least four times while it crosses the safe distance.
pub const MAX_STEP_OF_RF: f64 = 0.25;

/// The coarsest cell the simulation honours, as a fraction of r_f.
pub const MAX_CELL_OF_RF: f64 = 0.5;

/// Checks that every named value is a finite number in `[0, hi]` (`hi` infinite: any
/// non-negative number); the error names the first that is not.
///
/// ```
/// use fuzzypilot_sim::require_in_range;
/// assert_eq!(require_in_range("wind", &[("mean_mps", -1.0, f64::INFINITY)]).unwrap_err().to_string(),
///            "wind: mean_mps must be a non-negative number, got -1");
/// ```
pub fn require_in_range(section: &str, named: &[(&str, f64, f64)]) -> Result<(), SimError> {
    for &(name, v, hi) in named {
        if !(v.is_finite() && (0.0..=hi).contains(&v)) {
            let range = if hi.is_finite() {
                format!("between 0 and {hi}")
            } else {
                "a non-negative number".into()
            };
            return Err(SimError::Params(format!(
                "{section}: {name} must be {range}, got {v}"
            )));
        }
    }
    Ok(())
}

/// Whether a config value is its type's default: the `skip_serializing_if` of every opt-in
/// section, so a default config writes back without the sections it did not set.
pub fn is_default<T: Default + PartialEq>(v: &T) -> bool {
    *v == T::default()
}

/// Checks that every named value is a finite positive number; the error names the first that
/// is not, as `section: name must be a positive number, got v`.
///
/// ```
/// use fuzzypilot_sim::require_positive;
/// assert_eq!(require_positive("apf", &[("k_att", 1.0), ("k_rep", 0.0)]).unwrap_err().to_string(),
///            "apf: k_rep must be a positive number, got 0");
/// ```
pub fn require_positive(section: &str, named: &[(&str, f64)]) -> Result<(), SimError> {
    match named.iter().find(|(_, v)| !v.is_finite() || *v <= 0.0) {
        Some((name, v)) => Err(SimError::Params(format!(
            "{section}: {name} must be a positive number, got {v}"
        ))),
        None => Ok(()),
    }
}

/// Checks that a count setting lies in `[lo, hi]`; the error names the key.
///
/// ```
/// use fuzzypilot_sim::require_count;
/// assert_eq!(require_count("dwa", "turn_samples", 0, 1, 361).unwrap_err().to_string(),
///            "dwa: turn_samples must be between 1 and 361, got 0");
/// ```
pub fn require_count(
    section: &str,
    name: &str,
    v: usize,
    lo: usize,
    hi: usize,
) -> Result<(), SimError> {
    if (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(SimError::Params(format!(
            "{section}: {name} must be between {lo} and {hi}, got {v}"
        )))
    }
}

//! How a learning batch steps its environments: on the calling thread, or across its lanes
//! (the calling thread and helper threads, as many in all as rayon's threads: `lanes`). The
//! results are the same either way (each environment is stepped alone), so the choice is one
//! of speed, and the faster way depends on the machine and on the caller: a parallel step
//! pays for handing work over, which is cheap while the lanes spin between quick steps and
//! costs a thread wake-up each when the caller takes long between them (tens to hundreds of
//! µs on the 2-core development VM; docs/performance.md, fifth and sixth rounds of issue 27).

use std::time::Duration;

/// How a batch steps its environments.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Stepping {
    /// Whichever way took less time lately (the default): every 1,024 steps the batch times
    /// 16 steps each way, and takes the faster at the median for the rest of the round.
    #[default]
    Adaptive,
    /// Always on the calling thread.
    Serial,
    /// Always across the batch's lanes (one thread: on the calling thread).
    Parallel,
}

impl Stepping {
    /// The way named `s`: `adaptive`, `serial` or `parallel`.
    pub fn parse(s: &str) -> Result<Stepping, crate::error::StudyError> {
        match s {
            "adaptive" => Ok(Stepping::Adaptive),
            "serial" => Ok(Stepping::Serial),
            "parallel" => Ok(Stepping::Parallel),
            _ => Err(crate::error::StudyError::Options(format!(
                "unknown stepping `{s}` (adaptive, serial or parallel)"
            ))),
        }
    }
}

/// The adaptive choice, in rounds of [`Pacer::ROUND`] steps: [`Pacer::TRIAL`] steps on the
/// calling thread, as many across the lanes, then the rest of the round the way whose timed
/// steps took less time at the median. Only a trial's last steps are timed: the first ones of
/// a way pay for waking it (threads asleep, cold caches) and would make a switch look dearer
/// than it is. The median, not the sum: on a shared machine a step now and then loses
/// milliseconds to another tenant, and a sum let two such steps send a round of 1,024 steps
/// the slower way (docs/performance.md, issue 27, fourteenth round).
#[derive(Debug, Clone, Default)]
pub(crate) struct Pacer {
    pub(crate) stepping: Stepping,
    /// Steps taken since the batch began.
    steps: u64,
    /// The timed trial steps of this round, serial [0] and parallel [1].
    trial: [[Duration; Pacer::TIMED]; 2],
    /// This round's choice, once its trials are done.
    parallel: bool,
}

impl Pacer {
    /// Steps a round.
    pub(crate) const ROUND: u64 = 1024;
    /// Steps of a trial, each way.
    pub(crate) const TRIAL: u64 = 16;
    /// A trial's first steps, not timed.
    const WARM: u64 = 4;
    /// A trial's timed steps.
    const TIMED: usize = (Self::TRIAL - Self::WARM) as usize;

    /// Whether the next step of `n` environments goes across the lanes.
    pub(crate) fn parallel(&self, n: usize) -> bool {
        match self.stepping {
            Stepping::Serial => false,
            Stepping::Parallel => true,
            Stepping::Adaptive if n < 2 || rayon::current_num_threads() < 2 => false,
            Stepping::Adaptive => match self.steps % Self::ROUND {
                k if k < Self::TRIAL => false,
                k if k < 2 * Self::TRIAL => true,
                _ => self.parallel,
            },
        }
    }

    /// A step taken the `parallel` way took `took`.
    pub(crate) fn record(&mut self, parallel: bool, took: Duration) {
        let k = self.steps % Self::ROUND;
        if k < 2 * Self::TRIAL && k % Self::TRIAL >= Self::WARM {
            self.trial[usize::from(parallel)][(k % Self::TRIAL - Self::WARM) as usize] = took;
        }
        if k == 2 * Self::TRIAL - 1 {
            let [serial, across] = &mut self.trial;
            self.parallel = median(across) < median(serial);
        }
        self.steps += 1;
    }
}

/// The middle of `steps` (the upper of the two middle ones: their count is even).
fn median(steps: &mut [Duration]) -> Duration {
    let mid = steps.len() / 2;
    *steps.select_nth_unstable(mid).1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_adaptive_pacer_takes_the_faster_way_and_tries_both_each_round() {
        let two = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        for parallel_faster in [false, true] {
            let ways = two.install(|| rounds(parallel_faster));
            let (t, r) = (Pacer::TRIAL as usize, Pacer::ROUND as usize);
            for (k, &way) in ways.iter().enumerate() {
                let want = match k % r {
                    i if i < t => false,
                    i if i < 2 * t => true,
                    _ => parallel_faster,
                };
                assert_eq!(way, want, "step {k}");
            }
        }
        // One environment, one thread, or a fixed way: nothing to choose.
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        assert!(!one.install(|| Pacer::default().parallel(64)));
        assert!(!two.install(|| Pacer::default().parallel(1)));
        let fixed = Pacer {
            stepping: Stepping::Parallel,
            ..Pacer::default()
        };
        assert!(fixed.parallel(1));
    }

    /// A few steps of the faster way that lose milliseconds to the machine (another tenant,
    /// an interrupt) do not send the round the slower way, as the sum of a trial's steps did.
    #[test]
    fn a_few_slow_steps_do_not_send_the_round_the_slower_way() {
        let two = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let t = Pacer::TRIAL;
        let ways: Vec<bool> = two.install(|| {
            let mut p = Pacer::default();
            (0..Pacer::ROUND)
                .map(|k| {
                    let par = p.parallel(1024);
                    // Serial 800 µs a step; parallel 400 µs, but 10 ms for three of its
                    // twelve timed steps (9.6 ms against 33.6 ms in all).
                    let took = match par {
                        false => 800,
                        true if [t + 4, t + 9, t + 14].contains(&k) => 10_000,
                        true => 400,
                    };
                    p.record(par, Duration::from_micros(took));
                    par
                })
                .collect()
        });
        assert!(ways[..t as usize].iter().all(|&w| !w));
        assert!(ways[t as usize..].iter().all(|&w| w));
    }

    /// The ways of two rounds and a half, when the faster way takes 100 µs a step and the
    /// slower 400 µs, but the first step of a switch to the faster way 20 ms (it must not
    /// count).
    fn rounds(parallel_faster: bool) -> Vec<bool> {
        let mut p = Pacer::default();
        let mut ways: Vec<bool> = Vec::new();
        for _ in 0..5 * Pacer::ROUND / 2 {
            let par = p.parallel(64);
            let took = if par == parallel_faster {
                if ways.last() == Some(&par) {
                    100
                } else {
                    20_000
                }
            } else {
                400
            };
            ways.push(par);
            p.record(par, Duration::from_micros(took));
        }
        ways
    }
}

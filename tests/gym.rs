//! The learning environments' batch (issue 27): the study's environments, the study's rules,
//! an expert's actions that replay its flight, determinism, and bad actions named.

use fuzzypilot::gym::{NavBatch, ObservationKind, RewardWeights, StepEnd, Stepping};
use fuzzypilot::{PlannerKind, Planners, StudyConfig};
use fuzzypilot_sim::{Density, Outcome, env_seed};

struct Run {
    obs: Vec<f64>,
    fin: Vec<f64>,
    rew: Vec<f64>,
    ends: Vec<StepEnd>,
    act: Vec<f64>,
}

fn buffers(n: usize) -> Run {
    Run {
        obs: vec![0.0; 6 * n],
        fin: vec![0.0; 6 * n],
        rew: vec![0.0; n],
        ends: vec![StepEnd::default(); n],
        act: vec![0.0; 2 * n],
    }
}

#[test]
fn following_the_experts_actions_replays_the_planners_flight() {
    // The APF reads its visible list only within rho0, in the batch as in the study.
    for kind in [PlannerKind::Flc, PlannerKind::Apf] {
        replays(kind);
    }
}

fn replays(kind: PlannerKind) {
    let cfg = StudyConfig::default();
    let (seed, d) = (4, Density::Moderate);
    let mut b = NavBatch::new(
        &cfg,
        d,
        seed,
        1,
        ObservationKind::Paper,
        RewardWeights::default(),
        Some(kind),
    )
    .unwrap();
    let mut r = buffers(1);
    let mut steps = 0u64;
    let mut total = 0.0;
    let end = loop {
        b.expert_actions(&mut r.act);
        b.step(&r.act, &mut r.obs, &mut r.fin, &mut r.rew, &mut r.ends)
            .unwrap();
        steps += 1;
        total += r.rew[0];
        if r.ends[0].terminated || r.ends[0].truncated {
            break r.ends[0];
        }
    };
    // The same environment flown by the planner in the study.
    let g = cfg.generate(d, env_seed(seed, d, 0)).unwrap();
    let flc = Planners::new(&cfg)
        .unwrap()
        .fly(kind, &g.scenario, &g.world, None)
        .unwrap();
    assert_eq!(end.outcome, Some(flc.outcome), "{kind:?}");
    assert_eq!(end.env_index, 0);
    assert_eq!(steps, flc.steps, "{kind:?}");
    // The return: progress to the target (the straight distance, 1 point per 100 m) and the
    // end's bonus, less the turning.
    if flc.outcome == Outcome::Reached {
        assert!(total > 10.0, "{total}");
    }
    // The next episode is the study's environment 1.
    assert_eq!(
        b.step(&r.act, &mut r.obs, &mut r.fin, &mut r.rew, &mut r.ends)
            .map(|_| r.ends[0].env_index)
            .unwrap(),
        1
    );
}

#[test]
fn a_pool_replays_its_environments_generated_once() {
    // Pool of 2, one environment: episodes 0, 1, 2, 3 fly study environments 0, 1, 0, 1.
    let cfg = StudyConfig::default();
    let (seed, d) = (4, Density::Moderate);
    let mut b = NavBatch::pooled(
        &cfg,
        d,
        seed,
        1,
        ObservationKind::Paper,
        RewardWeights::default(),
        Some(PlannerKind::Flc),
        Some(2),
    )
    .unwrap();
    assert_eq!((b.pool(), b.generated()), (Some(2), 1));
    let planners = Planners::new(&cfg).unwrap();
    let mut r = buffers(1);
    for episode in 0..3u64 {
        let mut steps = 0u64;
        let end = loop {
            b.expert_actions(&mut r.act);
            b.step(&r.act, &mut r.obs, &mut r.fin, &mut r.rew, &mut r.ends)
                .unwrap();
            steps += 1;
            if r.ends[0].terminated || r.ends[0].truncated {
                break r.ends[0];
            }
        };
        // The pooled world is the study's, byte for byte: the FLC flies its flight.
        let index = episode % 2;
        let g = cfg.generate(d, env_seed(seed, d, index)).unwrap();
        let flc = planners
            .fly(PlannerKind::Flc, &g.scenario, &g.world, None)
            .unwrap();
        assert_eq!(end.env_index, index);
        assert_eq!((end.outcome, steps), (Some(flc.outcome), flc.steps));
        // The observation written with the end is the next episode's: environment 1, 0, 1.
        assert_eq!(b.env_indices().collect::<Vec<_>>(), [(episode + 1) % 2]);
    }
    // Four episodes started, two environments generated.
    assert_eq!(b.generated(), 2);
    // Another master seed: other worlds, generated again.
    b.reset(Some(5), &mut r.obs).unwrap();
    assert_eq!(b.generated(), 3);
    let err = NavBatch::pooled(
        &cfg,
        d,
        seed,
        1,
        ObservationKind::Paper,
        RewardWeights::default(),
        None,
        Some(0),
    )
    .err()
    .unwrap();
    assert!(
        err.to_string().contains("pool must hold at least 1"),
        "{err}"
    );
}

#[test]
fn a_pool_generates_each_environment_once_under_parallel_starts() {
    // 64 environments over a pool of 8, started on two threads: eight generations, however
    // the threads meet on a pooled environment.
    let threads = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let b = threads.install(|| {
        NavBatch::pooled(
            &StudyConfig::default(),
            Density::Simple,
            3,
            64,
            ObservationKind::Paper,
            RewardWeights::default(),
            None,
            Some(8),
        )
        .unwrap()
    });
    assert_eq!(b.generated(), 8);
}

/// 300 steps of 64 environments on `threads` threads, stepped the `stepping` way: every
/// observation and reward.
fn rollout(threads: usize, stepping: Stepping) -> (Vec<f64>, Vec<f64>) {
    let n = 64;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut b = simple_batch(&StudyConfig::default(), 7, n);
        b.set_stepping(stepping);
        let mut r = buffers(n);
        let mut obs = Vec::new();
        let mut rew = Vec::new();
        b.reset(None, &mut r.obs).unwrap();
        for k in 0..300 {
            for (j, a) in r.act.chunks_mut(2).enumerate() {
                // A fixed, varied pattern of actions.
                a[0] = ((k * 7 + j * 3) % 11) as f64 / 5.0 - 1.0;
                a[1] = ((k + j) % 5) as f64 / 2.0 - 1.0;
            }
            b.step(&r.act, &mut r.obs, &mut r.fin, &mut r.rew, &mut r.ends)
                .unwrap();
            obs.extend_from_slice(&r.obs);
            rew.extend_from_slice(&r.rew);
        }
        (obs, rew)
    })
}

#[test]
fn rollouts_are_the_same_whatever_the_thread_count() {
    // Serial, parallel or adaptive steps, on one thread, two or three (the batch's lanes take
    // every second or third environment), restarts generated one by one or in parallel as
    // they come: the same rollouts.
    let want = rollout(1, Stepping::Serial);
    for (threads, stepping) in [
        (2, Stepping::Serial),
        (2, Stepping::Parallel),
        (3, Stepping::Parallel),
        (2, Stepping::Adaptive),
        (1, Stepping::Parallel),
    ] {
        assert!(rollout(threads, stepping) == want, "{threads} {stepping:?}");
    }
}

/// `n` environments of density simple from master seed `seed`, the paper's observation,
/// default rewards, no expert.
fn simple_batch(cfg: &StudyConfig, seed: u64, n: usize) -> NavBatch {
    NavBatch::new(
        cfg,
        Density::Simple,
        seed,
        n,
        ObservationKind::Paper,
        RewardWeights::default(),
        None,
    )
    .unwrap()
}

#[test]
fn episodes_that_end_together_restart_alike_whatever_the_thread_count() {
    // A 5 s time limit (100 steps) and every vehicle flying straight at its least speed:
    // all 16 episodes time out on the same step, and their 16 next environments are
    // generated in one parallel pass.
    let mut cfg = StudyConfig::default();
    cfg.flight.time_limit_s = Some(5.0);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let n = 16;
            let mut b = simple_batch(&cfg, 3, n);
            let mut r = buffers(n);
            for a in r.act.chunks_mut(2) {
                a.copy_from_slice(&[0.0, -1.0]);
            }
            let mut steps = 0;
            while r.ends.iter().all(|e| e.outcome.is_none()) {
                b.step(&r.act, &mut r.obs, &mut r.fin, &mut r.rew, &mut r.ends)
                    .unwrap();
                steps += 1;
            }
            let outcomes: Vec<_> = r.ends.iter().map(|e| (e.outcome, e.env_index)).collect();
            let now: Vec<u64> = b.env_indices().collect();
            (steps, outcomes, now, b.generated(), r.obs, r.fin)
        })
    };
    let one = run(1);
    assert_eq!(one, run(2));
    let (steps, outcomes, now, generated, _, _) = one;
    assert_eq!(steps, 100);
    for (j, (o, flown)) in outcomes.into_iter().enumerate() {
        assert_eq!((o, flown), (Some(Outcome::Timeout), j as u64));
    }
    assert_eq!(now, (16..32).collect::<Vec<u64>>());
    assert_eq!(generated, 32);
}

#[test]
fn bad_actions_and_settings_are_named() {
    let cfg = StudyConfig::default();
    let mut b = simple_batch(&cfg, 1, 2);
    let mut r = buffers(2);
    r.act[3] = f64::NAN;
    let e = b
        .step(&r.act, &mut r.obs, &mut r.fin, &mut r.rew, &mut r.ends)
        .unwrap_err()
        .to_string();
    assert!(e.contains("action [1, 1] is NaN"), "{e}");
    let e = b
        .step(&[0.0; 3], &mut r.obs, &mut r.fin, &mut r.rew, &mut r.ends)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("actions must have shape (2, 2), got 3 values"),
        "{e}"
    );
    let w = RewardWeights {
        progress: f64::INFINITY,
        ..RewardWeights::default()
    };
    let e = NavBatch::new(&cfg, Density::Simple, 1, 2, ObservationKind::Paper, w, None)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("reward weight `progress` must be finite"), "{e}");
    let e = NavBatch::new(
        &cfg,
        Density::Simple,
        1,
        2,
        ObservationKind::Paper,
        RewardWeights::default(),
        Some(PlannerKind::Optimal),
    )
    .err()
    .unwrap()
    .to_string();
    assert!(e.contains("not an expert"), "{e}");
}

#[test]
fn observations_lie_in_their_bounds() {
    let mut b = NavBatch::new(
        &StudyConfig::default(),
        Density::Complex,
        3,
        8,
        ObservationKind::Paper,
        RewardWeights::default(),
        None,
    )
    .unwrap();
    let bounds = b.obs_bounds();
    let mut r = buffers(8);
    b.reset(None, &mut r.obs).unwrap();
    for k in 0..2000 {
        for a in r.act.chunks_mut(2) {
            a[0] = if k % 200 < 100 { 0.3 } else { -0.3 };
            a[1] = 1.0;
        }
        b.step(&r.act, &mut r.obs, &mut r.fin, &mut r.rew, &mut r.ends)
            .unwrap();
        let ended = r
            .fin
            .chunks(6)
            .zip(&r.ends)
            .filter(|(_, e)| e.terminated || e.truncated);
        for o in r.obs.chunks(6).chain(ended.map(|(o, _)| o)) {
            for (v, (lo, hi)) in o.iter().zip(&bounds) {
                assert!(*v >= *lo && *v <= *hi, "{v} outside [{lo}, {hi}]: {o:?}");
            }
        }
    }
}

//! fuzzypilot: Monte Carlo study runner.

//! What every bench shares: criterion's settings.

use criterion::Criterion;

/// Criterion with 0.5 s of warm-up and 2 s of measurement per bench, then the
/// command line's settings.
pub fn criterion() -> Criterion {
    Criterion::default()
        .warm_up_time(std::time::Duration::from_millis(500))
        .measurement_time(std::time::Duration::from_secs(2))
        .configure_from_args()
}

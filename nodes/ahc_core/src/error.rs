//! Run-time errors of the model (parameter errors live in `params`).

/// A simulation step that could not be completed. The caller's safe reaction
/// is to put the valve to neutral and stop.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StepError {
    #[error("state became non-finite at t = {t:.6} s ({state})")]
    NonFinite { t: f64, state: &'static str },
    #[error("step size fell below {min_step:e} s at t = {t:.6} s: the model is too stiff or discontinuous here")]
    StepTooSmall { t: f64, min_step: f64 },
    #[error("singular iteration matrix at t = {t:.6} s")]
    Singular { t: f64 },
}

//! `sasra._sasra`: the extension module under the `sasra` Python package. It binds the
//! simulator side of sasra (scenes, rendering, navigation, the environment, VLN-CE's files, the
//! metrics and the evaluator) and nothing of the models: the package never builds burn.
//!
//! The Python surface is habitat-lab's, as VLN-CE calls it: [`env::Env`] (`reset`, `step`,
//! `episode_over`, `get_metrics`, `current_episode`), [`env::VectorEnv`] (`reset`, `reset_at`,
//! `step`, `pause_at`, `current_episodes`, `call_at`, ...), plus the benchmark generator, the
//! judge ([`judge::evaluate_policy`], writing `sasra eval`'s files) and VLN-CE's episode files.
//! `sasra/__init__.py` re-exports it and adds the gymnasium wrappers.

mod config;
mod env;
mod episode;
mod judge;
mod obs;

use pyo3::prelude::*;

pyo3::create_exception!(
    sasra,
    SasraError,
    pyo3::exceptions::PyException,
    "A file, field or episode sasra cannot use; the message names it and says what was expected."
);

/// Any error of sasra's crates as a Python `SasraError` with the CLI's message.
pub(crate) fn sasra_err(e: impl std::fmt::Display) -> PyErr {
    SasraError::new_err(e.to_string())
}

#[pymodule]
fn _sasra(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("SasraError", m.py().get_type::<SasraError>())?;
    m.add_class::<env::Env>()?;
    m.add_class::<env::VectorEnv>()?;
    m.add_class::<episode::Episode>()?;
    m.add_class::<episode::Instruction>()?;
    m.add_function(wrap_pyfunction!(judge::generate_benchmark, m)?)?;
    m.add_function(wrap_pyfunction!(judge::evaluate_builtin, m)?)?;
    m.add_function(wrap_pyfunction!(judge::evaluate_policy, m)?)?;
    m.add_function(wrap_pyfunction!(judge::read_dataset_json, m)?)?;
    m.add_function(wrap_pyfunction!(judge::write_dataset_json, m)?)?;
    m.add("INSTRUCTION_LENGTH", obs::INSTRUCTION_LENGTH)?;
    m.add("ACTIONS", env::ACTION_NAMES)?;
    m.add("METRIC_KEYS", sasra_metrics::EpisodeMetrics::KEYS)?;
    Ok(())
}

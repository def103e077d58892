use std::path::PathBuf;

/// What stops a training run.
#[derive(Debug, thiserror::Error)]
pub enum ProtocolError {
    #[error(transparent)]
    Agent(#[from] sasra_agent::AgentError),
    #[error(transparent)]
    Model(#[from] sasra_model::ModelError),
    #[error(transparent)]
    Eval(#[from] sasra_eval::EvalError),
    #[error(transparent)]
    Data(#[from] sasra_data::DataError),
    #[error(transparent)]
    Events(#[from] sasra_events::EventsError),
    /// The feature store could not be opened, read or written.
    #[error("feature store {}: {problem}", path.display())]
    Store { path: PathBuf, problem: String },
    /// A run directory, store or checkpoint made with other settings.
    #[error(
        "{}: this {what} was made with {field} = {stored}; now {field} = {now}{hint}. Use another --out for another configuration",
        path.display(),
        hint = flag_hint(field)
    )]
    Mismatch {
        path: PathBuf,
        what: String,
        field: String,
        stored: String,
        now: String,
    },
    /// A benchmark directory without a split the protocol needs.
    #[error("{}: {problem}", path.display())]
    Benchmark { path: PathBuf, problem: String },
    /// An option that does not fit.
    #[error("{field}: {problem}")]
    Options {
        field: &'static str,
        problem: String,
    },
    /// A run file that cannot be read back (damaged, truncated, another program's).
    #[error("{}: {problem}", path.display())]
    RunFile { path: PathBuf, problem: String },
    /// A file that could not be written or read.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
}

/// ` (--batch-size)` for `protocol.batch_size`: the flag a user changed, when the field is one.
fn flag_hint(field: &str) -> String {
    let last = field.rsplit('.').next().unwrap_or(field);
    if field.starts_with("protocol.") || field == "seed" || field == "shards" {
        format!(" (--{})", last.replace('_', "-"))
    } else {
        String::new()
    }
}

pub(crate) fn io(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> ProtocolError {
    let path = path.into();
    move |source| ProtocolError::Io { path, source }
}

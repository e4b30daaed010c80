//! The kinds of failure a user sees: bad input (exit code 2), a run that fails (exit code 1)
//! and a run a signal interrupted (128 + the signal's number, as a shell reports it).

use thiserror::Error;

/// Bad input (exit code 2): a scene that cannot be run, a command-line argument or an input
/// file that cannot be used. `key` names the offending TOML key (dotted path), particle, flag
/// or file.
#[derive(Debug, Error, Clone, PartialEq)]
#[error("{}", self.describe())]
pub struct SceneError {
    pub key: String,
    pub message: String,
    pub kind: InputKind,
}

/// What a [`SceneError`]'s key names, which its message says first.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputKind {
    /// A key of the scene (or of an accuracy spec), or a particle.
    Scene,
    /// A command-line flag (`--threads`) or argument (`FILES`).
    Argument,
    /// A file given on the command line, other than a scene (a replicate's CSV).
    File,
}

impl SceneError {
    /// An error at `key`: a flag (`--name`) or an argument placeholder (`FILES`) when the key
    /// reads as one, else a scene key.
    pub fn new(key: impl Into<String>, message: impl Into<String>) -> Self {
        let key = key.into();
        let argument = key.starts_with("--") || (!key.is_empty() && key.chars().all(|c| c.is_ascii_uppercase()));
        let kind = if argument { InputKind::Argument } else { InputKind::Scene };
        Self { key, message: message.into(), kind }
    }

    /// An error in the input file `path` (or `path:line`).
    pub fn in_file(path: impl Into<String>, message: impl Into<String>) -> Self {
        Self { key: path.into(), message: message.into(), kind: InputKind::File }
    }

    fn describe(&self) -> String {
        let (key, message) = (&self.key, &self.message);
        match self.kind {
            InputKind::Scene => format!("scene error at `{key}`: {message}"),
            InputKind::Argument => format!("bad argument `{key}`: {message}"),
            InputKind::File => format!("`{key}` {message}"),
        }
    }
}

/// A run that started but cannot go on; carries a diagnosis.
#[derive(Debug, Error)]
pub enum RunError {
    #[error("run stopped at step {step}: {diagnosis}")]
    Unstable { step: u64, diagnosis: String },
    #[error("i/o error writing `{path}`: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    /// Stopped on request (SIGINT, SIGTERM) after a whole step, its checkpoint written.
    #[error("interrupted by {signal} at step {step}")]
    Interrupted { step: u64, signal: &'static str, exit_code: u8 },
}

impl RunError {
    pub fn io(path: impl Into<String>, source: std::io::Error) -> Self {
        RunError::Io { path: path.into(), source }
    }

    /// 1 for a run that failed, 128 + the signal for an interrupted one (README, exit codes).
    pub fn exit_code(&self) -> u8 {
        match self {
            RunError::Interrupted { exit_code, .. } => *exit_code,
            RunError::Unstable { .. } | RunError::Io { .. } => 1,
        }
    }
}

/// What a command that validates its input and then runs scenes (`bench`, `accuracy`) fails
/// with: either kind, so that the CLI exits 2 or 1 by which, as `run` does.
#[derive(Debug, Error)]
pub enum Failure {
    #[error(transparent)]
    Input(#[from] SceneError),
    /// `context` names the run (the strategy, the setting) whose diagnosis follows.
    #[error("{context} failed: {source}")]
    Run {
        context: String,
        #[source]
        source: RunError,
    },
}

impl Failure {
    pub fn run(context: impl Into<String>, source: RunError) -> Self {
        Failure::Run { context: context.into(), source }
    }

    /// 2 for bad input, the run's own code for a run that failed (1; README, exit codes).
    pub fn exit_code(&self) -> u8 {
        match self {
            Failure::Input(_) => 2,
            Failure::Run { source, .. } => source.exit_code(),
        }
    }
}

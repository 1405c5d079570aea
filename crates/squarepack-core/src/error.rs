//! The two kinds of failure a caller must tell apart: bad input (their fault, fixable by them)
//! and a mesh we could not make (ours). Both carry a message that names the place.

/// Every fallible call in the core returns this.
pub type Result<T> = std::result::Result<T, Error>;

/// A failure, with a message that names the place (see the module documentation).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// The input is wrong: the message names the file, loop, point or field.
    #[error("{0}")]
    Input(String),
    /// The input was accepted but no valid mesh came out of it.
    #[error("{0}")]
    Mesh(String),
    /// The caller asked us to stop (Ctrl-C, a progress hook returning false).
    #[error("cancelled")]
    Cancelled,
}

impl Error {
    /// An [`Error::Input`] with this message.
    pub fn input(msg: impl Into<String>) -> Self {
        Error::Input(msg.into())
    }
    /// An [`Error::Mesh`] with this message.
    pub fn mesh(msg: impl Into<String>) -> Self {
        Error::Mesh(msg.into())
    }
    /// Prefix the message with where it happened (`"outer loop: "`, `"size field: "`).
    pub fn context(self, ctx: &str) -> Self {
        match self {
            Error::Input(m) => Error::Input(format!("{ctx}: {m}")),
            Error::Mesh(m) => Error::Mesh(format!("{ctx}: {m}")),
            Error::Cancelled => Error::Cancelled,
        }
    }
}

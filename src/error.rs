//! Errors: one type, [`UnjamError`], whose [`ErrorKind`] says what a user must act on.
//!
//! Reads nothing, writes nothing: every fallible operation of the crate returns this type.

use std::fmt;

/// What went wrong, so that a caller (the CLI, a script, a test) can react to it.
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub enum ErrorKind {
    /// A parameter outside its physical range (negative radius, μ < 0, e ∉ (0, 1], …).
    InvalidParameter,
    /// The time step exceeds the explicit stability limit of the stiffest contact.
    TimeStepTooLarge,
    /// A position, velocity or angular velocity became NaN or infinite.
    NonFinite,
    /// An overlap grew beyond the allowed fraction of a radius (the run is blowing up).
    ExcessiveOverlap,
    /// The ECS layout is not the one the hot loops need (e.g. particles split over tables).
    Layout,
    /// Reading or writing a file failed.
    Io,
    /// A checkpoint whose checksum or encoding is wrong: resuming from it would continue
    /// another trajectory.
    CorruptCheckpoint,
}

impl ErrorKind {
    /// The exit code of the `unjam` command for this kind (documented in
    /// `docs/architecture.md`): 1 bad input, 3 time step above the stability limit, 4 a run
    /// that blew up, 5 a file that could not be read or written, 6 a damaged checkpoint, 7 an
    /// internal layout error. (2 is the command line's own parse error.)
    pub fn exit_code(&self) -> u8 {
        match self {
            ErrorKind::InvalidParameter => 1,
            ErrorKind::TimeStepTooLarge => 3,
            ErrorKind::NonFinite | ErrorKind::ExcessiveOverlap => 4,
            ErrorKind::Io => 5,
            ErrorKind::CorruptCheckpoint => 6,
            ErrorKind::Layout => 7,
        }
    }
}

/// The crate's error: a kind plus a message that names the particle, step, file or value at
/// fault. Its `Debug` form is the message with the kind after it, so that a program whose
/// `main` returns this error (the examples) prints a sentence, not a struct.
#[derive(Clone, PartialEq)]
pub struct UnjamError {
    /// What went wrong.
    pub kind: ErrorKind,
    /// Human-readable context: what, where, and the values involved.
    pub message: String,
}

impl UnjamError {
    /// Builds an error of `kind` with `message`.
    pub fn new(kind: ErrorKind, message: impl Into<String>) -> Self {
        Self {
            kind,
            message: message.into(),
        }
    }

    /// Shorthand for [`ErrorKind::InvalidParameter`].
    pub fn invalid(message: impl Into<String>) -> Self {
        Self::new(ErrorKind::InvalidParameter, message)
    }
}

impl fmt::Display for UnjamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl fmt::Debug for UnjamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} [{:?}]", self.message, self.kind)
    }
}

impl std::error::Error for UnjamError {}

impl From<std::io::Error> for UnjamError {
    fn from(e: std::io::Error) -> Self {
        Self::new(ErrorKind::Io, e.to_string())
    }
}

/// The crate's result type.
pub type Result<T, E = UnjamError> = std::result::Result<T, E>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_debug_form_is_the_message_with_its_kind() {
        // What `fn main() -> Result<(), UnjamError>` prints after "Error: ".
        let e = UnjamError::new(
            ErrorKind::Io,
            "runs/x/manifest.ron: No such file or directory",
        );
        assert_eq!(
            format!("{e:?}"),
            "runs/x/manifest.ron: No such file or directory [Io]"
        );
    }
}

//! The error of the URDF loader and of the dynamics evaluated on a loaded robot.

use std::fmt;

/// What went wrong reading a URDF, adding a base, or evaluating the dynamics of a [`UrdfRobot`].
///
/// [`UrdfRobot`]: super::UrdfRobot
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum UrdfError {
    /// The text is not a URDF this loader accepts: malformed XML, a broken tree, a bad number, a
    /// non-physical inertia, ...
    Document {
        /// The file, if read with [`UrdfRobot::from_file`](super::UrdfRobot::from_file).
        path: Option<String>,
        /// 1-based line of the offending element.
        line: u32,
        /// 1-based column of the offending element.
        column: u32,
        /// The element as written, `<joint name="elbow">` or `<origin> in <joint name="elbow">`.
        element: String,
        /// What is wrong and what to write instead.
        message: String,
    },
    /// The file could not be read.
    Io {
        /// The file.
        path: String,
        /// The operating system's reason.
        message: String,
    },
    /// A base given to [`UrdfRobot::with_base`](super::UrdfRobot::with_base) is malformed.
    Base {
        /// What is wrong.
        message: String,
    },
    /// No link has this name.
    UnknownLink {
        /// The name asked for.
        name: String,
    },
    /// A state vector has the wrong length or holds NaN or an infinity.
    Input(crate::Error),
}

impl fmt::Display for UrdfError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Document { path, line, column, element, message } => {
                let source = path.as_deref().unwrap_or("urdf");
                write!(f, "{source}:{line}:{column}: {element}: {message}")
            }
            Self::Io { path, message } => write!(f, "cannot read `{path}`: {message}"),
            Self::Base { message } => write!(f, "base: {message}"),
            Self::UnknownLink { name } => {
                write!(f, "no link named `{name}`: see `UrdfRobot::links` for the names")
            }
            Self::Input(error) => error.fmt(f),
        }
    }
}

impl std::error::Error for UrdfError {}

impl From<crate::Error> for UrdfError {
    fn from(error: crate::Error) -> Self {
        Self::Input(error)
    }
}

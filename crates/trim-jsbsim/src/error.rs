//! Why a JSBSim aircraft could not be imported: each error names the file, the element or
//! property, and what was expected.

/// An import that failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ImportError {
    /// A file could not be read.
    #[error("{file}: cannot read: {message}")]
    Io {
        /// The path.
        file: String,
        /// The OS error.
        message: String,
    },
    /// Not well-formed XML.
    #[error("{file}: not valid XML: {message}")]
    Xml {
        /// The path.
        file: String,
        /// The parser's message (with line and column).
        message: String,
    },
    /// An element missing or of the wrong shape.
    #[error("{file}: {element}\n  expected {expected}")]
    Element {
        /// The path.
        file: String,
        /// Where (`metrics/wingarea`, `function aero/coefficient/CDq`, ...).
        element: String,
        /// What was expected.
        expected: String,
    },
    /// A part of the model that the closed form cannot take (yet), and why.
    #[error("{file}: {part}\n  refused: {reason}")]
    Refused {
        /// The path.
        file: String,
        /// The function, component or engine.
        part: String,
        /// Why.
        reason: String,
    },
    /// The model the import built, or the check against the functions, failed.
    #[error("{file}: {message}")]
    Model {
        /// The path.
        file: String,
        /// What failed.
        message: String,
    },
}

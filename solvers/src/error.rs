//! The error type of the calibration pipeline (`io`, `colmap`, `refine`, `ransac`, `calibrate`).
//!
//! Every message is one line that names the input (`origin`: a path or `<stdin>`) and, where
//! there is one, the offending track, view, field or line, so a binary can print it as is.

/// Why a calibration could not be produced.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("cannot read {path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("cannot write {path}: {source}")]
    Write {
        path: String,
        source: std::io::Error,
    },
    #[error("{origin}: the file is empty")]
    Empty { origin: String },
    #[error("{origin}: not UTF-8 text (invalid byte at offset {offset})")]
    NotUtf8 { origin: String, offset: usize },
    #[error("{origin}: malformed JSON at line {line}, column {column}: {message}")]
    Json {
        origin: String,
        line: usize,
        column: usize,
        message: String,
    },
    /// A field is missing, unknown, or of the wrong shape; `field` is a JSON path such as
    /// `tracks[3][1]`.
    #[error("{origin}: {field}: {message}")]
    Field {
        origin: String,
        field: String,
        message: String,
    },
    #[error("{origin}: tracks[{track}] is a duplicate of tracks[{first}]")]
    DuplicateTrack {
        origin: String,
        track: usize,
        first: usize,
    },
    /// The points of one view do not span the image plane (all identical or collinear).
    /// `view` counts from 1 (`tracks[*][view - 1]`).
    #[error("{origin}: view {view}: {message}")]
    DegenerateView {
        origin: String,
        view: usize,
        message: String,
    },
    #[error("{origin}: {found} tracks, but solver {solver} needs at least {needed}")]
    TooFewTracks {
        origin: String,
        found: usize,
        needed: usize,
        solver: String,
    },
    #[error("{path}:{line}: {message}")]
    Colmap {
        path: String,
        line: usize,
        message: String,
    },
    #[error("COLMAP model: {0}")]
    ColmapModel(String),
    /// A solver could not be set up (e.g. its embedded start data do not load).
    #[error("solver `{name}`: {message}")]
    SolverSetup { name: String, message: String },
    /// The synthetic evaluation (`evaluate`) could not draw a scene or a figure.
    #[error("evaluation: {0}")]
    Evaluation(String),
    #[error("refinement failed: {0}")]
    Refinement(String),
    #[error("no calibration found: {0}")]
    NoModel(String),
    #[error("invalid option: {0}")]
    Options(String),
    #[error("unknown solver `{name}` (known: {known})")]
    UnknownSolver { name: String, known: String },
    #[error(transparent)]
    Solve(#[from] crate::online::SolveError),
}

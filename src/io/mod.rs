//! File formats: point-cloud readers, mesh writers, the model file.
pub mod model_file;

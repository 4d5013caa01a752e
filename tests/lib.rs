//! Cross-crate integration and regression tests live in this package's test targets.

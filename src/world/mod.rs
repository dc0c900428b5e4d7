//! The world file: TOML schema, validation, and the typed scenario.

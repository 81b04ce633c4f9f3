//! The exact curved-beam engine (unit-load method); see `docs/mechanics.md`.

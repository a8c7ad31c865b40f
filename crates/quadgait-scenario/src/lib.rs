//! Scenario files for quadgait (skeleton).

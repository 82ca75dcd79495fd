//! Integrators for delay differential equations.

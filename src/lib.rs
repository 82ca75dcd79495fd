//! Torsional delayed resonators.

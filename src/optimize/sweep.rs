//! Sensitivity sweeps of thesis 4.1.5.

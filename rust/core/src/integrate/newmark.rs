//! Newmark-Newton integrator. STUB.

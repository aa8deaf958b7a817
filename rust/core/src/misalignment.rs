//! Rigid-coupling misalignment (SPEC 4): the prescribed offset d(phi) of flange node b relative
//! to flange node a, and its time derivatives. STUB.

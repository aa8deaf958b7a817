//! Lumped rigid disk (and coupling) mass, inertia and gyroscopic matrices. STUB.

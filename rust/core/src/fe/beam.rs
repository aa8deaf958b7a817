//! Timoshenko beam element (shear deformation and rotary inertia), 8 DOFs. STUB.

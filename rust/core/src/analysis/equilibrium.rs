//! Static equilibrium on nonlinear bearings (Newton with the bearing Jacobians). STUB.

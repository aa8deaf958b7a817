//! Speed profiles: constant, ramp, tabulated; the shaft angle is the integral of the speed. STUB.

mod newmark;
mod stepper;
mod tangent;
mod banded;

mod current;
mod newmark;
mod supports;
mod stepper;
mod tangent;
mod banded;

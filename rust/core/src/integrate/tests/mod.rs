mod current;
mod newmark;
mod supports;
mod stepper;
mod tangent;

mod current;
mod newmark;
mod stepper;
mod tangent;

mod newmark;
mod stepper;
mod tangent;

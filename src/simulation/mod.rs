pub mod checkpoint;
pub mod stepper;
pub mod trajectory;

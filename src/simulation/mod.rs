pub mod checkpoint;
pub mod coupled;
pub mod run;
pub mod stepper;
pub mod summary;
pub mod trajectory;

//! Lees–Edwards boundaries: a periodic box whose images up the gradient axis slide along the
//! flow. One claim per file; `steady.rs` is the steady shear that three of them share.

mod box_stress;
mod image_contact;
mod neighbor_list;
mod pressure_servo;
mod rate_change;
mod steady;
mod velocity_profile;

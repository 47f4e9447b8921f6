//! Lees–Edwards boundaries: a periodic box whose images up the gradient axis slide along the
//! flow. One claim per file.

mod image_contact;
mod neighbor_list;

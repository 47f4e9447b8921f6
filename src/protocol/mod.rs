//! Protocol actions: things that change the state on a trigger (fill, extract, stop). Systems
//! here run in the `Protocol` slot of the step; set-up helpers run before a run starts.

pub mod fill;

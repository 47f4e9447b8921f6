//! The physics stages of a step: neighbour search ([`broadphase`]), contact laws and storage
//! ([`contact`]), force accumulation ([`forces`]), integration ([`integrate`]) and the
//! sliding images of a shearing box ([`lees_edwards`]).
//!
//! Nothing here imports `scenario` or `io`. The order of these systems is set in
//! [`schedule`](crate::schedule) only.

pub mod broadphase;
pub mod contact;
pub mod forces;
pub mod integrate;
pub mod lees_edwards;
pub mod params;
pub mod share;
pub mod tasks;

/// Splits `data` into consecutive pieces at `ends` (each the end index of one piece).
pub(crate) fn split_at_ends<T>(
    mut data: &mut [T],
    ends: impl Iterator<Item = usize>,
) -> Vec<&mut [T]> {
    let mut out = Vec::new();
    let mut start = 0;
    for end in ends {
        let (head, tail) = std::mem::take(&mut data).split_at_mut(end - start);
        out.push(head);
        data = tail;
        start = end;
    }
    out
}

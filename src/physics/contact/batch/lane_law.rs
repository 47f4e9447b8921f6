//! Which lanes a contact stage runs: the combinations of laws the batches evaluate
//! ([`LaneModel`]) and the choice for a run's material table ([`LaneLaw`]). Reads the table's
//! laws; writes nothing. The kernel ([`contact::kernel`](crate::physics::contact::kernel))
//! dispatches on the model's const-generic code.

use crate::world::{ContactModel, ContactParams};

/// A combination of laws the batches have lanes for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LaneModel {
    /// The paper's law ([`ContactModel::LINEAR`]): [`evaluate_lanes`](super::evaluate_lanes).
    Paper,
    /// The linear law without rolling resistance ([`ContactModel::LINEAR_SLIDING`]):
    /// [`evaluate_lanes_sliding`](super::evaluate_lanes_sliding).
    LinearSliding,
    /// Hertz–Mindlin without rolling resistance ([`ContactModel::HERTZ_MINDLIN`]):
    /// [`evaluate_lanes_hertz`](super::evaluate_lanes_hertz).
    HertzMindlin,
}

impl LaneModel {
    /// Every lane model, in the order a tie in [`LaneLaw::of_table`] is broken.
    pub const ALL: [Self; 3] = [Self::Paper, Self::LinearSliding, Self::HertzMindlin];

    /// The combination of laws these lanes evaluate.
    pub const fn contact_model(self) -> ContactModel {
        match self {
            Self::Paper => ContactModel::LINEAR,
            Self::LinearSliding => ContactModel::LINEAR_SLIDING,
            Self::HertzMindlin => ContactModel::HERTZ_MINDLIN,
        }
    }
}

/// [`LaneModel::Paper`] as the kernel's const generic.
pub(crate) const LANE_PAPER: u8 = 0;
/// [`LaneModel::LinearSliding`] as the kernel's const generic.
pub(crate) const LANE_SLIDING: u8 = 1;
/// [`LaneModel::HertzMindlin`] as the kernel's const generic.
pub(crate) const LANE_HERTZ: u8 = 2;

/// Which laws the batches of a contact stage evaluate, and whether every pair has them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LaneLaw {
    /// The lanes the batches run.
    pub model: LaneModel,
    /// Every entry of the material table has these laws: no pair needs to be asked.
    pub uniform: bool,
}

impl LaneLaw {
    /// The lane law of a material table: the lane model that covers the most entries (the
    /// first of [`LaneModel::ALL`] on a tie, the paper's where none has lanes); uniform
    /// where it covers every entry. Which lanes run changes the speed only: a pair they do
    /// not cover runs the scalar law, with the same bits.
    pub fn of_table(table: &[ContactParams]) -> Self {
        let covered = |m: LaneModel| {
            table
                .iter()
                .filter(|p| p.model == m.contact_model())
                .count()
        };
        let mut model = LaneModel::Paper;
        for m in LaneModel::ALL {
            if covered(m) > covered(model) {
                model = m;
            }
        }
        let uniform = covered(model) == table.len();
        Self { model, uniform }
    }

    /// Whether the batches evaluate the laws of `p` (else the scalar law does).
    #[inline(always)]
    pub fn covers(self, p: &ContactParams) -> bool {
        p.model == self.model.contact_model()
    }
}

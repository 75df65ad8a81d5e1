//! Which box a simulated user takes next, and from which side.
//!
//! Which box a simulated user takes next and from which side: the nearest undelivered
//! box, or for an attentive user the one cheapest to line up behind, and the graspable
//! side cheapest to line up behind ([`approach_cost`]), each kept while it stays good
//! enough, so the user does not waver between two nearly equal choices.

use adof_sim::GripperState;

use crate::navigate::{approach_cost, grasp_headings};
use crate::policy::{Phase, TaskPolicy, TaskView};

/// How much a box just pushed away counts against taking it next, px of approach.
const PUSHED_COST: f32 = 300.0;

/// How much cheaper the other box must be before the user turns to it, px of approach.
const SWITCH_BOX_PX: f32 = 40.0;

impl TaskPolicy {
    /// The box the user wants next: for an attentive user
    /// ([`crate::PolicyConfig::attentive`]) the undelivered one cheapest to take (the
    /// [`approach_cost`] of its best side: distance, turn, a side the other box blocks
    /// or that faces a wall; more for a box just pushed on the way in), keeping the box
    /// it is after unless the other is clearly cheaper; else the nearest undelivered one.
    pub(crate) fn next_box(&self, state: &GripperState, view: &TaskView) -> Option<usize> {
        if let Some(b) = self.person_next_box(view) {
            return Some(b);
        }
        let open = (0..2).filter(|&b| !view.delivered[b]);
        if !self.config.attentive {
            // The original policy: the nearest box.
            let distance = |b: usize| state.boxes[b].position.length();
            return open.min_by(|&a, &b| distance(a).total_cmp(&distance(b)));
        }
        let cost = [0, 1].map(|b| {
            let pushed = if self.pushed == Some(b) {
                PUSHED_COST
            } else {
                0.0
            };
            self.side_costs(state, view, b)
                .into_iter()
                .fold(f32::INFINITY, f32::min)
                + pushed
        });
        let best = open.min_by(|&a, &b| cost[a].total_cmp(&cost[b]))?;
        match self.phase {
            Phase::Approach(b) | Phase::Enter(b) | Phase::Grasp(b)
                if !view.delivered[b] && cost[b] <= cost[best] + SWITCH_BOX_PX =>
            {
                Some(b)
            }
            _ => Some(best),
        }
    }

    /// The heading (relative) to grasp box `b` from: the cheapest of its graspable sides,
    /// keeping the side chosen before unless another is clearly cheaper.
    pub(crate) fn choose_side(&mut self, state: &GripperState, view: &TaskView, b: usize) -> f32 {
        if let Some(heading) = self.person_heading(state, b) {
            return heading;
        }
        let headings = grasp_headings(state, b, view.spikes);
        let costs = self.side_costs(state, view, b);
        let best = (0..costs.len())
            .min_by(|&i, &j| costs[i].total_cmp(&costs[j]))
            .unwrap_or(0);
        let keep = match self.side {
            Some((sb, k)) if sb == b && k < costs.len() && costs[k] <= costs[best] + 40.0 => k,
            _ => best,
        };
        self.side = Some((b, keep));
        headings[keep]
    }

    /// The [`approach_cost`] of each graspable side of box `b`, in the order of
    /// [`grasp_headings`].
    fn side_costs(&self, state: &GripperState, view: &TaskView, b: usize) -> Vec<f32> {
        grasp_headings(state, b, view.spikes)
            .into_iter()
            .map(|h| approach_cost(state, b, h, self.config.standoff_px, view.gripper))
            .collect()
    }

    /// The heading of the side chosen for box `b` (its first side if none was chosen).
    pub(crate) fn side_heading(&self, state: &GripperState, view: &TaskView, b: usize) -> f32 {
        if let Some(heading) = self.person_heading(state, b) {
            return heading;
        }
        let k = match self.side {
            Some((sb, k)) if sb == b => k,
            _ => 0,
        };
        let headings = grasp_headings(state, b, view.spikes);
        headings[k.min(headings.len() - 1)]
    }
}

//! The route length to a target as a field over the arena, around every obstacle.
//!
//! The field holds the shortest
//! way to the target from every point, around all the clearances at once and inside the
//! walls, so the cost-to-go has no hollow between two boxes, a box and its spike or a box
//! and a wall where no input makes progress and yet the target is not reached (a route
//! round only the first obstacle in the way has them). Where the straight way is clear
//! the length is exact; elsewhere it is read off a grid on which the distances were
//! spread from the target (Dijkstra, 16 neighbours), a way through a clearance costing
//! more the deeper it goes (a person would rather brush a box than go a long way round,
//! but not cut through it).

use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::sync::Arc;

use adof_core::scene::{ARENA_HEIGHT, ARENA_WIDTH};
use bevy::math::Vec2;

use crate::navigate::{Obstacle, distance_to_segment};

/// Cost of a radian of heading error, in pixels of route.
pub const HEADING_PX_PER_RAD: f32 = 60.0;

/// Cost of the fingers' whole travel, in pixels of route.
pub const FINGER_PX: f32 = 100.0;

/// Half the larger box's side, px: how close a held box comes to a wall.
pub const HELD_BOX_HALF_PX: f32 = 15.0;

/// Depth inside the clearances past which moving deeper pushes a box (the clearance holds
/// the open fingers' reach; a shallow entry only costs, as [`crate::preview::CostToGo::cost`] counts it).
pub const PUSHING_PX: f32 = 30.0;

/// Cost of a pixel of depth inside the clearances, px of route.
pub const INTRUSION_COST: f32 = 2.0;

/// Distance between grid nodes, px.
pub const SPACING_PX: f32 = 10.0;

/// Extra cost of a pixel travelled per pixel of depth inside clearances.
pub const DEPTH_COST: f32 = 0.05;

/// The grid's steps: the 8 neighbours and the 8 knight's moves (lengths within 3 % of
/// the straight line in every direction).
const STEPS: [(i32, i32); 16] = [
    (1, 0),
    (-1, 0),
    (0, 1),
    (0, -1),
    (1, 1),
    (1, -1),
    (-1, 1),
    (-1, -1),
    (1, 2),
    (2, 1),
    (-1, 2),
    (-2, 1),
    (1, -2),
    (2, -1),
    (-1, -2),
    (-2, -1),
];

/// The shortest-way lengths to one target in the world frame.
#[derive(Debug, Clone, PartialEq)]
pub struct RouteField {
    target: Vec2,
    /// The obstacles in the world, a clearance that holds the target cut down to it.
    obstacles: Vec<Obstacle>,
    /// Where the moving point may go: `|x| <= bound.x`, `|y| <= bound.y`.
    bound: Vec2,
    columns: usize,
    rows: usize,
    /// Length from each node (row-major from the canvas's lower left corner), infinite
    /// outside the bound.
    lengths: Vec<f32>,
}

/// A node waiting in the Dijkstra queue: its length and index, smallest length first.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Queued(f32, usize);

impl Eq for Queued {}

impl Ord for Queued {
    fn cmp(&self, other: &Self) -> Ordering {
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

impl PartialOrd for Queued {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl RouteField {
    /// The field of `target` (world) around `obstacles` (world) for a point kept within
    /// `bound`.
    pub fn new(target: Vec2, obstacles: &[Obstacle], bound: Vec2) -> Self {
        let obstacles = obstacles
            .iter()
            .map(|o| Obstacle {
                clearance: o.clearance.min(o.position.distance(target)),
                ..*o
            })
            .collect();
        let columns = (ARENA_WIDTH / SPACING_PX) as usize + 1;
        let rows = (ARENA_HEIGHT / SPACING_PX) as usize + 1;
        let mut field = Self {
            target,
            obstacles,
            bound,
            columns,
            rows,
            lengths: vec![f32::INFINITY; columns * rows],
        };
        field.spread();
        field
    }

    /// The world position of node (`column`, `row`).
    fn node(&self, column: usize, row: usize) -> Vec2 {
        Vec2::new(-ARENA_WIDTH / 2.0, -ARENA_HEIGHT / 2.0)
            + Vec2::new(column as f32, row as f32) * SPACING_PX
    }

    fn inside(&self, point: Vec2) -> bool {
        point.abs().cmple(self.bound).all()
    }

    /// How deep `point` lies inside the clearances, px (summed).
    fn depth(&self, point: Vec2) -> f32 {
        self.obstacles.iter().map(|o| o.depth_at(point)).sum()
    }

    /// Whether the straight way from `point` to the target goes no deeper into any
    /// clearance than `point` already is.
    fn clear_way(&self, point: Vec2) -> bool {
        self.obstacles.iter().all(|o| {
            let closest = distance_to_segment(o.position, point, self.target);
            closest + 1e-3 >= o.clearance.min(o.position.distance(point))
        })
    }

    /// Fills the nodes' lengths: exact where the way is clear, spread from those nodes
    /// elsewhere.
    fn spread(&mut self) {
        let nodes: Vec<Vec2> = (0..self.rows)
            .flat_map(|r| (0..self.columns).map(move |c| (c, r)))
            .map(|(c, r)| self.node(c, r))
            .collect();
        let inside: Vec<bool> = nodes.iter().map(|&at| self.inside(at)).collect();
        // Depths only where the way may go (a node outside is never reached).
        let depths: Vec<f32> = nodes
            .iter()
            .zip(&inside)
            .map(|(&at, &inside)| if inside { self.depth(at) } else { 0.0 })
            .collect();
        // The exact nodes wait in a sorted list beside the queue of spread ones: the pops
        // come in the same order as from one queue (smallest length, then index), at a
        // fraction of the cost.
        let mut seeds: Vec<Queued> = Vec::new();
        for (index, &at) in nodes.iter().enumerate() {
            if inside[index] && self.clear_way(at) {
                self.lengths[index] = at.distance(self.target);
                seeds.push(Queued(self.lengths[index], index));
            }
        }
        seeds.sort_unstable();
        let step_px = STEPS.map(|(dc, dr)| ((dc * dc + dr * dr) as f32).sqrt() * SPACING_PX);
        let mut queue = BinaryHeap::new();
        loop {
            // `Queued` orders the smallest length last, so the next pop is the greater.
            let from_seeds = match (seeds.last(), queue.peek()) {
                (Some(seed), Some(spread)) => seed > spread,
                (Some(_), None) => true,
                (None, Some(_)) => false,
                (None, None) => break,
            };
            let next_pop = if from_seeds { seeds.pop() } else { queue.pop() };
            let Some(Queued(length, index)) = next_pop else {
                break;
            };
            if length > self.lengths[index] {
                continue;
            }
            let (c, r) = ((index % self.columns) as i32, (index / self.columns) as i32);
            for (&(dc, dr), &step) in STEPS.iter().zip(&step_px) {
                let (nc, nr) = (c + dc, r + dr);
                if nc < 0 || nr < 0 || nc >= self.columns as i32 || nr >= self.rows as i32 {
                    continue;
                }
                let next = nr as usize * self.columns + nc as usize;
                if !inside[next] {
                    continue;
                }
                // The way goes from `next` to `index`: going deeper costs as the goal's
                // intrusion does, and past the pushing depth it stops (as a preview does).
                let deeper = depths[index] - depths[next];
                if deeper > 0.0 && depths[index] > PUSHING_PX {
                    continue;
                }
                let cost = step * (1.0 + DEPTH_COST * (depths[index] + depths[next]) / 2.0)
                    + INTRUSION_COST * deeper.max(0.0);
                if length + cost < self.lengths[next] {
                    self.lengths[next] = length + cost;
                    queue.push(Queued(length + cost, next));
                }
            }
        }
    }

    /// The length of the way from `point` (world) to the target: straight where that is
    /// clear, else interpolated between the grid nodes around it (the point kept within
    /// the bound first, as the walls keep it).
    pub fn length(&self, point: Vec2) -> f32 {
        let point = point.clamp(-self.bound, self.bound);
        if self.clear_way(point) {
            return point.distance(self.target);
        }
        let cell = (point - self.node(0, 0)) / SPACING_PX;
        let (c, r) = (cell.x.floor() as usize, cell.y.floor() as usize);
        let (fx, fy) = (cell.x - c as f32, cell.y - r as f32);
        let mut sum = 0.0;
        let mut weights = 0.0;
        for (dc, dr, w) in [
            (0, 0, (1.0 - fx) * (1.0 - fy)),
            (1, 0, fx * (1.0 - fy)),
            (0, 1, (1.0 - fx) * fy),
            (1, 1, fx * fy),
        ] {
            let (nc, nr) = ((c + dc).min(self.columns - 1), (r + dr).min(self.rows - 1));
            let length = self.lengths[nr * self.columns + nc];
            if length.is_finite() && w > 0.0 {
                sum += w * length;
                weights += w;
            }
        }
        if weights > 0.0 {
            sum / weights
        } else {
            point.distance(self.target)
        }
    }
}

/// The last field built, kept while its target and obstacles stay where they were (to
/// the pixel): boxes at rest and a fixed target need one field for many decisions.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FieldCache {
    last: Option<(Vec<i32>, Arc<RouteField>)>,
}

impl FieldCache {
    /// The field of `target` around `obstacles` within `bound` (all world), built anew
    /// only when one of them moved a pixel.
    pub fn field(&mut self, target: Vec2, obstacles: &[Obstacle], bound: Vec2) -> Arc<RouteField> {
        let pixel = |v: f32| v.round() as i32;
        let mut key = vec![
            pixel(target.x),
            pixel(target.y),
            pixel(bound.x),
            pixel(bound.y),
        ];
        for o in obstacles {
            key.extend([pixel(o.position.x), pixel(o.position.y), pixel(o.clearance)]);
        }
        match &self.last {
            Some((k, field)) if *k == key => field.clone(),
            _ => {
                let field = Arc::new(RouteField::new(target, obstacles, bound));
                self.last = Some((key, field.clone()));
                field
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BOUND: Vec2 = Vec2::new(375.0, 275.0);

    #[test]
    fn without_obstacles_the_length_is_the_distance() {
        let field = RouteField::new(Vec2::new(100.0, -50.0), &[], BOUND);
        for p in [
            Vec2::ZERO,
            Vec2::new(-300.0, 200.0),
            Vec2::new(101.0, -50.0),
        ] {
            assert!((field.length(p) - p.distance(Vec2::new(100.0, -50.0))).abs() < 1e-3);
        }
    }

    #[test]
    fn the_way_round_a_disc_is_about_as_long_as_its_geodesic() {
        let disc = Obstacle {
            position: Vec2::ZERO,
            clearance: 80.0,
        };
        let target = Vec2::new(150.0, 0.0);
        let field = RouteField::new(target, &[disc], BOUND);
        let from = Vec2::new(-150.0, 0.0);
        // Two tangents of sqrt(150^2 - 80^2) and the arc between them.
        let tangent = (150.0f32 * 150.0 - 80.0 * 80.0).sqrt();
        let arc = 80.0 * (std::f32::consts::PI - 2.0 * (80.0f32 / 150.0).acos());
        let geodesic = 2.0 * tangent + arc;
        let length = field.length(from);
        assert!(
            length > geodesic * 0.97 && length < geodesic * 1.08,
            "{length} against {geodesic}"
        );
    }

    #[test]
    fn the_field_falls_towards_the_target_from_everywhere() {
        // Two overlapping discs and a wall close by: from every node outside the
        // clearances some neighbour lies closer to the target, until it is reached.
        let discs = [
            Obstacle {
                position: Vec2::new(0.0, 0.0),
                clearance: 80.0,
            },
            Obstacle {
                position: Vec2::new(40.0, 70.0),
                clearance: 70.0,
            },
        ];
        let target = Vec2::new(120.0, 40.0);
        let field = RouteField::new(target, &discs, BOUND);
        for x in (-360..=360).step_by(40) {
            for y in (-260..=260).step_by(40) {
                let mut at = Vec2::new(x as f32, y as f32);
                for _ in 0..400 {
                    if at.distance(target) < 6.0 {
                        break;
                    }
                    let next = (0..32)
                        .map(|k| {
                            at + Vec2::from_angle(k as f32 / 32.0 * std::f32::consts::TAU) * 5.0
                        })
                        .min_by(|a, b| field.length(*a).total_cmp(&field.length(*b)))
                        .unwrap();
                    assert!(
                        field.length(next) < field.length(at),
                        "stuck at {at} on the way from ({x}, {y})"
                    );
                    at = next;
                }
                assert!(at.distance(target) < 6.0, "from ({x}, {y}) ended at {at}");
            }
        }
    }

    #[test]
    fn the_cache_builds_again_only_when_something_moved() {
        let mut cache = FieldCache::default();
        let disc = Obstacle {
            position: Vec2::new(10.0, 0.0),
            clearance: 50.0,
        };
        let a = cache.field(Vec2::new(100.0, 0.0), &[disc], BOUND);
        let b = cache.field(Vec2::new(100.2, 0.1), &[disc], BOUND);
        assert!(Arc::ptr_eq(&a, &b));
        let moved = Obstacle {
            position: Vec2::new(12.0, 0.0),
            ..disc
        };
        let c = cache.field(Vec2::new(100.0, 0.0), &[moved], BOUND);
        assert!(!Arc::ptr_eq(&a, &c));
    }
}

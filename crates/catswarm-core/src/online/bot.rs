//! One robot's state during the run: its plan and how it is getting on.

use crate::geometry::{Point, SAME_POINT};
use crate::online::navigate::{GoalField, GoalFields};
use crate::workspace::Workspace;

/// How many points of a replanned route a robot holds at a time (Step 6.6 replans often).
const ROUTE_POINTS: usize = 48;

/// An order to back off for another robot (see [`super::deadlock`]).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Evade {
    /// The robot served.
    pub for_robot: usize,
    /// The priority of the order: that of the root of the chain (lower wins).
    pub priority: u32,
    pub refuge: Point,
    /// The step after which the order lapses in any case.
    pub deadline: usize,
}

/// One robot's state during the run.
#[derive(Debug, Clone)]
pub(crate) struct Bot {
    pub pos: Point,
    pub goal: Point,
    /// The plan; `path[cursor]` is the next point.
    pub path: Vec<Point>,
    pub cursor: usize,
    /// `suffix[k]`: length of the plan from `path[k]` to its end.
    pub(crate) suffix: Vec<f64>,
    /// Length of the way beyond the plan's last point, when the plan is a replanned route's
    /// first points only (0: the plan ends at the goal, or is an evasion's way).
    pub(crate) tail: f64,
    pub arrived: bool,
    /// Best remaining length since the plan was last set, and steps since it last improved.
    pub(crate) best: f64,
    pub stall: u32,
    pub evade: Option<Evade>,
    /// Fixed priority drawn from the seed; lower decides first among equals and wins deadlocks.
    pub rank: u32,
    /// Steps since the robot was last on its goal: the longer, the more it may push (PIBT).
    pub age: u32,
    /// A joint replan's positions for the coming steps, first first (see `joint`), and the
    /// partner who follows the other half in lockstep.
    pub script: std::collections::VecDeque<Point>,
    pub partner: usize,
}

impl Bot {
    /// Push priority: age first, then rank (a lower rank wins). Higher is stronger.
    pub(crate) fn priority(&self) -> u64 {
        ((self.age as u64) << 32) | (u32::MAX - self.rank) as u64
    }
}

impl Bot {
    /// A robot on its start with its offline path, before step 1.
    pub(crate) fn at_start(start: Point, goal: Point, rank: u32, path: Vec<Point>) -> Bot {
        let mut b = Bot {
            pos: start,
            goal,
            path: Vec::new(),
            cursor: 0,
            suffix: Vec::new(),
            tail: 0.0,
            arrived: start.distance(goal) <= SAME_POINT,
            best: 0.0,
            stall: 0,
            evade: None,
            rank,
            age: 0,
            script: std::collections::VecDeque::new(),
            partner: usize::MAX,
        };
        b.set_path(path);
        b
    }

    pub fn set_path(&mut self, path: Vec<Point>) {
        let mut suffix = vec![0.0; path.len()];
        for k in (0..path.len().saturating_sub(1)).rev() {
            suffix[k] = suffix[k + 1] + path[k].distance(path[k + 1]);
        }
        self.path = path;
        self.suffix = suffix;
        self.tail = 0.0;
        self.cursor = self
            .path
            .iter()
            .position(|p| p.distance(self.pos) > 1e-12)
            .unwrap_or(self.path.len());
        self.best = self.remaining();
        self.stall = 0;
    }

    /// The next point of the plan (the robot's position when the plan is used up).
    pub fn next_point(&self) -> Point {
        self.path.get(self.cursor).copied().unwrap_or(self.pos)
    }

    /// A replanned route: its first points and the length of the rest.
    pub fn set_route(&mut self, (path, tail): (Vec<Point>, f64)) {
        self.set_path(path);
        self.tail = tail;
        self.best = self.remaining();
    }

    /// Remaining length of the plan from the current position.
    pub fn remaining(&self) -> f64 {
        self.tail
            + match self.path.get(self.cursor) {
                Some(p) => self.pos.distance(*p) + self.suffix[self.cursor],
                None => 0.0,
            }
    }

    /// Extends a partial route before the robot runs out of it.
    pub(crate) fn extend_route(&mut self, ws: &Workspace, f: &GoalField) {
        if self.tail <= 0.0 || self.cursor + ROUTE_POINTS / 4 < self.path.len() {
            return;
        }
        let last = *self.path.last().unwrap_or(&self.pos);
        if let Some((more, tail)) = f.route_within(ws, last, ROUTE_POINTS) {
            let (cursor, best, stall) = (self.cursor, self.best, self.stall);
            let mut path = std::mem::take(&mut self.path);
            path.extend_from_slice(&more[1..]);
            self.set_path(path);
            (self.cursor, self.best, self.stall, self.tail) = (cursor, best, stall, tail);
        }
    }

    /// The next `n` points of the plan.
    pub fn ahead(&self, n: usize) -> &[Point] {
        let end = (self.cursor + n).min(self.path.len());
        &self.path[self.cursor.min(end)..end]
    }
}

impl Bot {
    /// Replans robot `i` from where it stands along its goal field (Step 6.6): the route's first
    /// points and the length of the rest. `false`, the plan unchanged, when the goal cannot be
    /// reached from there.
    pub(crate) fn replan(&mut self, i: usize, ws: &Workspace, fields: &mut GoalFields) -> bool {
        let (goal, pos) = (self.goal, self.pos);
        match fields
            .field(ws, i, goal, pos)
            .and_then(|f| f.route_within(ws, pos, ROUTE_POINTS))
        {
            Some(route) => {
                self.set_route(route);
                true
            }
            None => false,
        }
    }
}

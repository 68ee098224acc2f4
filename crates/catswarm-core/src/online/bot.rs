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
    /// Steps the robot has stood on its goal without a break, and how many times in a row it has
    /// left its goal before it had stood there [`BOUNCE_STEPS`] steps (pushed off by a robot
    /// whose own last moves pass too close to this goal, and back).
    pub(crate) home_for: u32,
    pub(crate) bounces: u32,
}

/// An arrival that lasts fewer steps than this and ends with the robot off its goal again is a
/// bounce, not an arrival (see [`Bot::book_arrival`]).
pub(crate) const BOUNCE_STEPS: u32 = 8;
/// Bounces in a row after which the robot counts as stalled.
pub(crate) const BOUNCES: u32 = 10;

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
            home_for: 0,
            bounces: 0,
        };
        b.set_path(path);
        b
    }

    pub fn set_path(&mut self, path: Vec<Point>) {
        // The suffix's buffer kept from plan to plan (a robot replans after every seek move),
        // unless it is far longer than this plan needs (see `replan`).
        let mut suffix = std::mem::take(&mut self.suffix);
        if suffix.capacity() > 2 * path.len().max(ROUTE_POINTS) {
            suffix = Vec::new();
        }
        suffix.clear();
        suffix.resize(path.len(), 0.0);
        // Each leg's length first (the roots independent of each other), then the sums from
        // the end: `suffix[k] = suffix[k + 1] + |path[k] path[k + 1]|`, the same additions.
        for (s, w) in suffix.iter_mut().zip(path.windows(2)) {
            *s = w[0].distance(w[1]);
        }
        if let Some(last) = suffix.last_mut() {
            *last = 0.0;
        }
        for k in (0..path.len().saturating_sub(1)).rev() {
            suffix[k] += suffix[k + 1];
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
        let Some(f) = fields.field(ws, i, goal, pos) else {
            return false;
        };
        // The plan's buffer reused for the new route, unless it is far longer (the offline plan,
        // or one extended many times): kept, it would hold that memory for the rest of the run
        // (the ring of 1,000's peak grew from 93 to 100 MB).
        let mut path = std::mem::take(&mut self.path);
        if path.capacity() > 2 * ROUTE_POINTS {
            path = Vec::new();
        }
        match f.route_within_into(ws, pos, ROUTE_POINTS, &mut path) {
            Some(tail) => {
                self.set_route((path, tail));
                true
            }
            None => {
                self.path = path;
                false
            }
        }
    }
}

impl Bot {
    /// Books whether the robot stands on its goal after a step, and returns whether it keeps
    /// bouncing off it: two robots whose goals lie so close that each one's last move passes
    /// within the separation of the other's goal can push each other off in turn for ever, each
    /// arrival resetting the stall count. Beyond the paper: such a robot counts as stalled, so
    /// that the deadlock handling (a back-off, or the pair's joint replan) takes it up.
    /// A robot that leaves its goal while a block may come near it is getting out of the block's
    /// way (`block_near`): that is no bounce.
    pub(crate) fn book_arrival(&mut self, block_near: bool) -> bool {
        if self.pos.distance(self.goal) <= SAME_POINT {
            self.home_for += 1;
            if self.home_for >= BOUNCE_STEPS {
                self.bounces = 0;
            }
        } else {
            if self.home_for > 0 && self.home_for < BOUNCE_STEPS && !block_near {
                self.bounces += 1;
            }
            self.home_for = 0;
        }
        self.bounces >= BOUNCES && self.home_for == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bot() -> Bot {
        Bot::at_start(Point::new(0.0, 0.0), Point::new(1.0, 0.0), 0, vec![])
    }

    #[test]
    fn arrivals_that_do_not_last_count_as_bounces_and_a_lasting_one_clears_them() {
        let mut b = bot();
        let (home, off) = (b.goal, Point::new(0.0, 0.0));
        let mut stalled = false;
        for _ in 0..BOUNCES {
            b.pos = home;
            assert!(
                !b.book_arrival(false) && !b.book_arrival(false),
                "home: not stalled"
            );
            b.pos = off;
            stalled = b.book_arrival(false);
        }
        assert!(stalled, "{BOUNCES} short stays in a row");
        assert_eq!(b.bounces, BOUNCES);
        b.pos = home;
        for _ in 0..BOUNCE_STEPS {
            b.book_arrival(false);
        }
        assert_eq!(b.bounces, 0, "a stay of BOUNCE_STEPS steps is an arrival");
        b.pos = off;
        assert!(
            !b.book_arrival(false),
            "leaving after a lasting stay is no bounce"
        );
    }

    #[test]
    fn leaving_the_goal_with_a_block_near_is_no_bounce() {
        let mut b = bot();
        for _ in 0..2 * BOUNCES {
            b.pos = b.goal;
            b.book_arrival(true);
            b.pos = Point::new(0.0, 0.0);
            assert!(!b.book_arrival(true));
        }
        assert_eq!(b.bounces, 0);
    }

    #[test]
    fn a_robot_that_never_reaches_its_goal_never_bounces() {
        let mut b = bot();
        for _ in 0..50 {
            assert!(!b.book_arrival(false));
        }
        assert_eq!(b.bounces, 0);
    }
}

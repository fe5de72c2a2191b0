//! The game at the level of single frames: the player's pixel position, the objects, gravity,
//! jumping, and the six primitive actions that the options are built from.

use rand::{Rng, RngExt};

use super::level::{
    BOLT, CELL, DOORS, DOORS_CLOSED_AT_START, GOLD_START, HANDLES, HANDLES_UP_AT_START, HEIGHT,
    KEY_START, KEY_USED, Switch, TRIGGERS, Tile, WIDTH, layout_tile,
};

/// Horizontal move per frame, in pixels (the game's `x_incr`).
pub(crate) const X_STEP: i64 = CELL / 10;
/// Vertical move per frame, in pixels (`y_incr`): climbing, jumping and falling.
pub(crate) const Y_STEP: i64 = CELL / 10;
/// Half the player's width; the player is a full cell tall.
const HALF_WIDTH: i64 = CELL / 4;
/// Reward of a frame.
const STEP_REWARD: f64 = -1.0;
/// Reward of a frame in which the player starts a jump.
const JUMP_REWARD: f64 = -5.0;
/// A handle's angle lies in [0.85, 1] when up and in [0, 0.15] when down.
const HANDLE_UP_ANGLES: (f64, f64) = (0.85, 1.0);
const HANDLE_DOWN_ANGLES: (f64, f64) = (0.0, 0.15);
/// Probability that working a handle flips it; otherwise it only wiggles in place.
const FLIP_PROBABILITY: f64 = 0.8;

/// One primitive action of a frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Action {
    Nop,
    Up,
    Down,
    Left,
    Right,
    Jump,
    Interact,
}

/// A thing the player can carry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Item {
    Key,
    Gold,
}

/// The full situation of the game. The player's position is the top centre of its sprite, in
/// pixels, y growing downwards.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Game {
    pub x: i64,
    pub y: i64,
    pub handle_up: [bool; 2],
    pub handle_angle: [f64; 2],
    pub door_closed: [bool; 3],
    pub bolt_locked: bool,
    pub key: (i64, i64),
    pub gold: (i64, i64),
    /// What the player carries, in the order picked up; it decides where each item is shown.
    pub bag: Vec<Item>,
    /// Frames of rising left in the current jump.
    jump_ticker: u32,
}

fn uniform(rng: &mut dyn Rng, (lo, hi): (f64, f64)) -> f64 {
    lo + (hi - lo) * rng.random::<f64>()
}

/// A standard normal draw (Box–Muller), so the game needs nothing but the caller's `Rng`.
fn gaussian(rng: &mut dyn Rng) -> f64 {
    let u: f64 = 1.0 - rng.random::<f64>(); // in (0, 1], so the log is finite
    let v: f64 = rng.random::<f64>();
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

/// Whether the point (`x`, `y`) lies strictly within `radius` of the centre of cell `cell`.
fn near(cell: (i64, i64), radius: f64, x: f64, y: f64) -> bool {
    let cx = (cell.0 * CELL) as f64 + CELL as f64 / 2.0;
    let cy = (cell.1 * CELL) as f64 + CELL as f64 / 2.0;
    ((x - cx).powi(2) + (y - cy).powi(2)).sqrt() < radius
}

impl Game {
    /// The level at the start of an episode: the player on the top ladder, a little off its
    /// centre (x ~ N(0, 2 px), y ~ |N(0, 1.33 px)|, both cut towards zero), the handle angles
    /// drawn within their position's range.
    pub fn start(rng: &mut dyn Rng) -> Self {
        let dx = (gaussian(rng) * CELL as f64 / 24.0).trunc() as i64;
        let dy = (gaussian(rng) * CELL as f64 / 36.0).abs().trunc() as i64;
        let mut angles = [0.0; 2];
        for (angle, up) in angles.iter_mut().zip(HANDLES_UP_AT_START) {
            *angle = uniform(rng, angle_range(up));
        }
        Self::placed(dx, dy, angles)
    }

    /// The level at the start with the player exactly on the top ladder's centre and each handle
    /// in the middle of its position's range.
    pub fn nominal() -> Self {
        let mid = |up| {
            let (lo, hi) = angle_range(up);
            (lo + hi) / 2.0
        };
        Self::placed(0, 0, HANDLES_UP_AT_START.map(mid))
    }

    fn placed(dx: i64, dy: i64, handle_angle: [f64; 2]) -> Self {
        let (cx, cy) = first_free_cell();
        Self {
            x: cx * CELL + CELL / 2 + dx,
            y: cy * CELL + dy,
            handle_up: HANDLES_UP_AT_START,
            handle_angle,
            door_closed: DOORS_CLOSED_AT_START,
            bolt_locked: true,
            key: KEY_START,
            gold: GOLD_START,
            bag: Vec::new(),
            jump_ticker: 0,
        }
    }

    /// What is at pixel (`x`, `y`): the layout, with closed doors over it.
    pub fn tile_at(&self, x: i64, y: i64) -> Tile {
        if !(0..WIDTH).contains(&x) || !(0..HEIGHT).contains(&y) {
            return Tile::Wall;
        }
        let cell = (x / CELL, y / CELL);
        match DOORS.iter().position(|&d| d == cell) {
            Some(i) if self.door_closed[i] => Tile::Door,
            _ => layout_tile(cell.0, cell.1),
        }
    }

    /// What is at the centre of cell (`cx`, `cy`).
    pub fn tile_at_cell(&self, cx: i64, cy: i64) -> Tile {
        self.tile_at(cx * CELL + CELL / 2, cy * CELL + CELL / 2)
    }

    /// The player's cell: the column of its centre, the row of its middle.
    pub fn player_cell(&self) -> (i64, i64) {
        (
            self.x.div_euclid(CELL),
            (self.y + CELL / 2).div_euclid(CELL),
        )
    }

    /// The point the game measures reach from: the player's horizontal centre, half way down.
    fn reach_point(&self) -> (f64, f64) {
        (self.x as f64, self.y as f64 + CELL as f64 / 2.0)
    }

    /// Whether a handle, a closed door, the bolt, the key or the coin is in cell (`cx`, `cy`).
    pub fn object_at(&self, cx: i64, cy: i64) -> bool {
        let c = (cx, cy);
        self.closed_door_at(cx, cy)
            || HANDLES.contains(&c)
            || BOLT == c
            || self.key == c
            || self.gold == c
    }

    /// Whether a closed door is in cell (`cx`, `cy`).
    pub fn closed_door_at(&self, cx: i64, cy: i64) -> bool {
        DOORS
            .iter()
            .zip(self.door_closed)
            .any(|(&d, closed)| closed && d == (cx, cy))
    }

    /// Whether the player carries `item`.
    pub fn has(&self, item: Item) -> bool {
        self.bag.contains(&item)
    }

    /// The handles within reach (radius ¾ cell), in object order.
    fn handles_in_reach(&self) -> impl Iterator<Item = usize> + '_ {
        let (x, y) = self.reach_point();
        (0..HANDLES.len()).filter(move |&i| near(HANDLES[i], CELL as f64 * 0.75, x, y))
    }

    fn bolt_in_reach(&self) -> bool {
        let (x, y) = self.reach_point();
        near(BOLT, CELL as f64 / 2.0, x, y)
    }

    /// Whether interacting does something here: a handle in reach, or the bolt with the key.
    pub fn can_interact(&self) -> bool {
        self.handles_in_reach().next().is_some() || (self.bolt_in_reach() && self.has(Item::Key))
    }

    /// The four frames above the player's head are free at its centre and 4 px either side.
    fn up_clear(&self) -> bool {
        [-X_STEP, 0, X_STEP]
            .iter()
            .all(|&dx| (-Y_STEP..0).all(|dy| self.tile_at(self.x + dx, self.y + dy) == Tile::Open))
    }

    /// A ladder at the player's left or right edge, at its head, its top or its feet.
    pub fn can_go_up(&self) -> bool {
        if self.y <= 1 {
            return false;
        }
        [-Y_STEP, 0, CELL - Y_STEP].iter().any(|&dy| {
            [-HALF_WIDTH, HALF_WIDTH]
                .iter()
                .any(|&dx| self.tile_at(self.x + dx, self.y + dy) == Tile::Ladder)
        })
    }

    /// A ladder at the player's left or right edge anywhere from its top to 4 px below its feet.
    pub fn can_go_down(&self) -> bool {
        (0..CELL + Y_STEP).any(|dy| {
            [-HALF_WIDTH, HALF_WIDTH]
                .iter()
                .any(|&dx| self.tile_at(self.x + dx, self.y + dy) == Tile::Ladder)
        })
    }

    fn side_clear(&self, x: i64) -> bool {
        [Y_STEP, CELL - Y_STEP]
            .iter()
            .all(|&dy| !matches!(self.tile_at(x, self.y + dy), Tile::Wall | Tile::Door))
    }

    /// No wall or closed door 4 px beyond the player's left edge, near its top or its feet.
    pub fn can_go_left(&self) -> bool {
        self.side_clear(self.x - HALF_WIDTH - X_STEP)
    }

    /// The same on the right.
    pub fn can_go_right(&self) -> bool {
        self.side_clear(self.x + HALF_WIDTH + X_STEP)
    }

    /// Nothing but open space at the player's top and 2 px below its feet, near either edge.
    pub fn can_fall(&self) -> bool {
        [-HALF_WIDTH + 2, HALF_WIDTH - 2].iter().all(|&dx| {
            [0, CELL + 2]
                .iter()
                .all(|&dy| self.tile_at(self.x + dx, self.y + dy) == Tile::Open)
        })
    }

    /// One frame: the action, then jumping or gravity, then picking up what the player touches.
    /// Returns the frame's reward.
    pub fn step(&mut self, action: Action, rng: &mut dyn Rng) -> f64 {
        let (mut dx, mut dy) = (0, 0);
        match action {
            Action::Up if self.can_go_up() => dy = noisy(-Y_STEP, rng),
            Action::Down if self.can_go_down() => dy = noisy(Y_STEP, rng),
            Action::Left if self.can_go_left() => dx = noisy(-X_STEP, rng),
            Action::Right if self.can_go_right() => dx = noisy(X_STEP, rng),
            Action::Jump if !self.can_go_down() && self.up_clear() => {
                // 22 or 23 frames of rising (the game's `random() > 0.25`).
                self.jump_ticker = if rng.random::<f64>() > 0.25 { 23 } else { 22 };
            }
            Action::Interact => self.interact(rng),
            _ => {}
        }
        if self.jump_ticker > 0 {
            if self.up_clear() {
                dy = -Y_STEP;
            }
            self.jump_ticker -= 1;
        } else if self.can_fall() {
            dy = Y_STEP;
        }
        self.x += dx;
        if dy > 0 && self.can_fall() {
            // Fall pixel by pixel so as to land exactly on the floor.
            for _ in 0..dy {
                self.y += 1;
                if !self.can_fall() {
                    break;
                }
            }
        } else {
            self.y += dy;
        }
        self.pick_up();
        if action == Action::Jump {
            JUMP_REWARD
        } else {
            STEP_REWARD
        }
    }

    fn interact(&mut self, rng: &mut dyn Rng) {
        let handles: Vec<usize> = self.handles_in_reach().collect();
        for h in handles {
            if rng.random::<f64>() <= FLIP_PROBABILITY {
                let up = !self.handle_up[h];
                self.set(Switch::Handle(h), up, rng);
            } else {
                self.handle_angle[h] = uniform(rng, angle_range(self.handle_up[h]));
            }
        }
        if self.bolt_in_reach() && self.has(Item::Key) {
            self.set(Switch::Bolt, false, rng);
            self.bag.retain(|&i| i != Item::Key);
            self.key = KEY_USED;
        }
    }

    /// Sets `switch` to `value` and, when that changes it, fires its triggers (the game's
    /// `set_val`): a switch already being worked further up the chain is left alone, which is
    /// what stops the two coupled handles from flipping each other back.
    fn set(&mut self, switch: Switch, value: bool, rng: &mut dyn Rng) {
        self.set_guarded(switch, value, &mut Vec::new(), rng);
    }

    fn set_guarded(
        &mut self,
        switch: Switch,
        value: bool,
        busy: &mut Vec<Switch>,
        rng: &mut dyn Rng,
    ) {
        let changed = match switch {
            Switch::Door(d) => std::mem::replace(&mut self.door_closed[d], value) != value,
            Switch::Bolt => std::mem::replace(&mut self.bolt_locked, value) != value,
            Switch::Handle(h) => {
                let changed = std::mem::replace(&mut self.handle_up[h], value) != value;
                if changed {
                    self.handle_angle[h] = uniform(rng, angle_range(value));
                }
                changed
            }
        };
        if !changed {
            return;
        }
        busy.push(switch);
        for rule in TRIGGERS
            .iter()
            .filter(|r| r.source == switch && r.when == value)
        {
            if !busy.contains(&rule.target) {
                self.set_guarded(rule.target, rule.value, busy, rng);
            }
        }
        busy.retain(|&s| s != switch);
    }

    /// The key and the coin go into the bag when the player touches them (within half a cell);
    /// the bag is shown along the bottom row from the right.
    fn pick_up(&mut self) {
        let (x, y) = self.reach_point();
        for item in [Item::Key, Item::Gold] {
            let at = match item {
                Item::Key => self.key,
                Item::Gold => self.gold,
            };
            if near(at, CELL as f64 / 2.0, x, y) {
                let slot = (
                    super::level::COLUMNS - 1 - self.bag.len() as i64,
                    super::level::ROWS - 1,
                );
                match item {
                    Item::Key => self.key = slot,
                    Item::Gold => self.gold = slot,
                }
                self.bag.push(item);
            }
        }
    }

    /// The observed state: the game's `get_state()`, each position divided by the level's size.
    pub fn observe(&self) -> Vec<f64> {
        let (w, h) = (WIDTH as f64, HEIGHT as f64);
        let cell_x = |c: i64| (c * CELL) as f64 / w;
        let cell_y = |c: i64| (c * CELL) as f64 / h;
        vec![
            self.x as f64 / w,
            self.y as f64 / h,
            self.handle_angle[0],
            self.handle_angle[1],
            cell_x(self.key.0),
            cell_y(self.key.1),
            if self.bolt_locked { 1.0 } else { 0.0 },
            cell_x(self.gold.0),
            cell_y(self.gold.1),
        ]
    }
}

fn angle_range(up: bool) -> (f64, f64) {
    if up {
        HANDLE_UP_ANGLES
    } else {
        HANDLE_DOWN_ANGLES
    }
}

/// The first cell, row by row from the top, that is not wall: where the player starts.
fn first_free_cell() -> (i64, i64) {
    (0..super::level::ROWS)
        .flat_map(|cy| (0..super::level::COLUMNS).map(move |cx| (cx, cy)))
        .find(|&(cx, cy)| layout_tile(cx, cy) != Tile::Wall)
        .unwrap_or((0, 0))
}

/// A move of between half and all of `full` pixels, rounded to a whole pixel.
fn noisy(full: i64, rng: &mut dyn Rng) -> i64 {
    let (a, b) = (full as f64 / 2.0, full as f64);
    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
    uniform(rng, (lo, hi)).round_ties_even() as i64
}

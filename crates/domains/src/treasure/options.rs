//! The nine options of the game: where each may start (its initiation set, decided on the grid of
//! cells) and the frame-by-frame policy that runs it to its end.

use rand::Rng;

use super::game::{Action, Game, X_STEP};
use super::level::{CELL, ROWS, Tile};

/// The options, in the game's order (their [`SkillId`](pamdp_core::SkillId)s are 0 to 8).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TreasureOption {
    /// Walk left along the floor to the next place of interest: a ladder above or below, a wall
    /// or closed door ahead, an object, or the edge of a drop.
    GoLeft,
    /// Walk right, likewise.
    GoRight,
    /// Climb the ladder at hand to its top.
    UpLadder,
    /// Climb down the ladder at hand to its foot.
    DownLadder,
    /// Work the handle in reach (it flips with probability 0.8) or, carrying the key, open the
    /// bolt in reach (the key is used up).
    Interact,
    /// Step off the floor to the left and drop to the floor below.
    DownLeft,
    /// Step off to the right and drop.
    DownRight,
    /// Jump up and to the left onto a ledge one row up, one or two cells over.
    JumpLeft,
    /// Jump up and to the right, likewise.
    JumpRight,
}

impl TreasureOption {
    /// All options, in order.
    pub const ALL: [TreasureOption; 9] = [
        Self::GoLeft,
        Self::GoRight,
        Self::UpLadder,
        Self::DownLadder,
        Self::Interact,
        Self::DownLeft,
        Self::DownRight,
        Self::JumpLeft,
        Self::JumpRight,
    ];

    /// The option's skill id in the environment's skill list.
    pub fn id(self) -> pamdp_core::SkillId {
        pamdp_core::SkillId(self as u32)
    }

    /// The option's name: the game's class name without `_option`.
    pub fn name(self) -> &'static str {
        match self {
            Self::GoLeft => "go_left",
            Self::GoRight => "go_right",
            Self::UpLadder => "up_ladder",
            Self::DownLadder => "down_ladder",
            Self::Interact => "interact",
            Self::DownLeft => "down_left",
            Self::DownRight => "down_right",
            Self::JumpLeft => "jump_left",
            Self::JumpRight => "jump_right",
        }
    }

    /// The option of a skill id, if any.
    pub fn from_id(id: pamdp_core::SkillId) -> Option<Self> {
        Self::ALL.get(id.index()).copied()
    }

    fn dir(self) -> i64 {
        match self {
            Self::GoLeft | Self::DownLeft | Self::JumpLeft => -1,
            _ => 1,
        }
    }
}

/// An option cut short after this many frames stops where it is. No option of this level needs
/// more than a few hundred; the cap only guards against a policy that cannot finish (the game
/// itself would loop for ever there).
pub const MAX_FRAMES: u32 = 5_000;

/// What running an option did, frame by frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OptionRun {
    /// The summed reward of the frames: −1 each, −5 for the frame that starts a jump.
    pub reward: f64,
    /// How many frames it took.
    pub frames: u32,
    /// Whether it was stopped at [`MAX_FRAMES`] before its own termination.
    pub cut_short: bool,
}

/// Whether the x centre of cell column `cx` is within a frame's move of the player.
fn close_enough_x(g: &Game, cx: i64) -> bool {
    let target = cx * CELL + CELL / 2;
    (target - g.x).abs() < X_STEP
}

/// Where a walk in direction `dir` from the player's cell ends: the first cell over that is of
/// interest. `None` when there is none before the left edge (the game does not check the right).
fn walk_target(g: &Game, dir: i64) -> Option<(i64, i64)> {
    let (mut cx, cy) = g.player_cell();
    loop {
        cx += dir;
        if cx < 0 {
            return None;
        }
        let interesting = g.tile_at_cell(cx, cy - 1) == Tile::Ladder
            || g.tile_at_cell(cx, cy + 1) == Tile::Ladder
            || g.tile_at_cell(cx + dir, cy) == Tile::Wall
            || g.object_at(cx, cy)
            || g.closed_door_at(cx + dir, cy)
            || g.tile_at_cell(cx + dir, cy + 1) == Tile::Open;
        if interesting {
            return Some((cx, cy));
        }
    }
}

/// Where a drop one cell over in direction `dir` lands: the first non-open cell below.
fn drop_target(g: &Game, dir: i64) -> Option<(i64, i64)> {
    let (cx, cy) = g.player_cell();
    let (tx, mut ty) = (cx + dir, cy + 1);
    while g.tile_at_cell(tx, ty) == Tile::Open {
        ty += 1;
        if ty >= ROWS {
            return None;
        }
    }
    Some((tx, ty))
}

/// An open cell with wall right under it: somewhere a jump can land.
fn landing(g: &Game, cx: i64, cy: i64) -> bool {
    g.tile_at_cell(cx, cy) == Tile::Open && g.tile_at_cell(cx, cy + 1) == Tile::Wall
}

/// Where a jump in direction `dir` lands: one row up, one cell over, else two.
fn jump_target(g: &Game, dir: i64) -> Option<(i64, i64)> {
    let (cx, cy) = g.player_cell();
    [cx + dir, cx + 2 * dir]
        .into_iter()
        .find(|&tx| landing(g, tx, cy - 1))
        .map(|tx| (tx, cy - 1))
}

/// The cell an option heads for, when it heads for one; `Err(())` when it cannot run. The game
/// computes the same cell again on the option's first frame, from the same state.
fn plan(g: &Game, option: TreasureOption) -> Result<Option<(i64, i64)>, ()> {
    use TreasureOption::*;
    let (cx, cy) = g.player_cell();
    let dir = option.dir();
    match option {
        GoLeft | GoRight => {
            let target = walk_target(g, dir).ok_or(())?;
            // Every cell from here to the target must be open with a floor under it.
            let mut x = cx;
            while (x - target.0) * dir <= 0 {
                if g.tile_at_cell(x, cy) != Tile::Open || g.tile_at_cell(x, cy + 1) == Tile::Open {
                    return Err(());
                }
                x += dir;
            }
            Ok(Some(target))
        }
        UpLadder => g.can_go_up().then_some(None).ok_or(()),
        DownLadder => g.can_go_down().then_some(None).ok_or(()),
        Interact => g.can_interact().then_some(None).ok_or(()),
        DownLeft | DownRight => {
            let open = |x, y| g.tile_at_cell(x, y) == Tile::Open;
            if !open(cx + dir, cy) || !open(cx + dir, cy + 1) {
                return Err(());
            }
            // The game does not check the drop's floor up front; the bottom row is all wall,
            // so a drop always finds one here.
            drop_target(g, dir).map(Some).ok_or(())
        }
        JumpLeft | JumpRight => {
            let open = |x, y| g.tile_at_cell(x, y) == Tile::Open;
            if !open(cx, cy - 1) || !open(cx + dir, cy - 1) {
                return Err(());
            }
            jump_target(g, dir).map(Some).ok_or(())
        }
    }
}

/// Whether `option` can start from `g`: the game's `can_run()`.
pub(crate) fn can_run(g: &Game, option: TreasureOption) -> bool {
    plan(g, option).is_ok()
}

/// Runs `option` from `g` frame by frame until its policy says it is done (the frame that says so
/// is still played, as in the game), or for [`MAX_FRAMES`] frames. `None` when it cannot start.
pub(crate) fn run(g: &mut Game, option: TreasureOption, rng: &mut dyn Rng) -> Option<OptionRun> {
    use TreasureOption::*;
    let target = plan(g, option).ok()?;
    let target_x = target.map_or(0, |t| t.0);
    let dir = option.dir();
    let toward = if dir < 0 { Action::Left } else { Action::Right };
    let away = if dir < 0 { Action::Right } else { Action::Left };
    let mut run = OptionRun {
        reward: 0.0,
        frames: 0,
        cut_short: true,
    };
    while run.frames < MAX_FRAMES {
        let first = run.frames == 0;
        let (action, done) = match option {
            GoLeft | GoRight => (toward, close_enough_x(g, target_x)),
            UpLadder => match g.can_go_up() {
                true => (Action::Up, false),
                false => (Action::Nop, true),
            },
            DownLadder => match g.can_go_down() {
                true => (Action::Down, false),
                false => (Action::Nop, true),
            },
            Interact => (Action::Interact, true),
            DownLeft | DownRight => match close_enough_x(g, target_x) {
                true => (Action::Nop, !g.can_fall()),
                false => (toward, false),
            },
            JumpLeft | JumpRight => {
                let blocked = match dir < 0 {
                    true => !g.can_go_left(),
                    false => !g.can_go_right(),
                };
                if first {
                    (Action::Jump, false)
                } else if close_enough_x(g, target_x) {
                    (Action::Nop, !g.can_fall())
                } else if !g.can_fall() && blocked {
                    // Standing against the ledge's side: step back to get round it.
                    (away, false)
                } else {
                    (toward, false)
                }
            }
        };
        run.reward += g.step(action, rng);
        run.frames += 1;
        if done {
            run.cut_short = false;
            break;
        }
    }
    Some(run)
}

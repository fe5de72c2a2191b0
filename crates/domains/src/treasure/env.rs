//! [`Treasure`]: the Treasure Game as a pamdp-core [`Environment`].

use pamdp_core::{Environment, ParameterSpace, Skill, SkillId, State, StateSpace, Step};
use rand::Rng;

use super::game::{Game, Item};
use super::goals::goal_reached;
use super::level::{CELL, COLUMNS, GOLD_START, HEIGHT, KEY_START, KEY_USED, ROWS, WIDTH};
use super::options::{self, OptionRun, TreasureOption};
use crate::{Error, Result};

/// The state variables, in order: the game's `get_state_descriptors()`. Positions are pixels
/// divided by the level's width (672) or height (624); the angles lie in [0, 1]; `bolt.locked`
/// is 1 or 0.
pub const STATE_NAMES: [&str; 9] = [
    "playerx",
    "playery",
    "handle1.angle",
    "handle2.angle",
    "key.x",
    "key.y",
    "bolt.locked",
    "goldcoin.x",
    "goldcoin.y",
];

/// The Treasure Game of Konidaris, Kaelbling & Lozano-Pérez (JAIR 2018): climb down into the
/// dungeon, fetch the key, open the bolt, take the gold coin and climb back to the top. Nine
/// options without parameters ([`TreasureOption`]); a state of nine variables
/// ([`STATE_NAMES`]). Randomness (start offset, handle angles, whether a handle flips, the
/// length of each frame's move and of each jump) comes from the `Rng` passed in.
///
/// An option that cannot run leaves everything as it was and earns 0; one that runs earns the
/// game's reward, −1 per frame and −5 for a frame that starts a jump.
#[derive(Clone, Debug)]
pub struct Treasure {
    space: StateSpace,
    skills: Vec<Skill>,
    game: Game,
}

impl Treasure {
    /// The game, set up as at the start of an episode with the player exactly on the top ladder's
    /// centre and the handles at the middle of their ranges (until the first
    /// [`reset`](Environment::reset)).
    ///
    /// # Errors
    /// None in practice; [`Error::State`] should the state or skill names be refused.
    pub fn new() -> Result<Self> {
        let space = StateSpace::new(STATE_NAMES).map_err(Error::State)?;
        let skills = TreasureOption::ALL
            .iter()
            .map(|o| Skill::new(o.name(), ParameterSpace::none()))
            .collect::<pamdp_core::Result<Vec<_>>>()
            .map_err(Error::State)?;
        Ok(Self {
            space,
            skills,
            game: Game::nominal(),
        })
    }

    /// The current state.
    pub fn state(&self) -> State {
        self.game.observe()
    }

    /// The player's cell (column, row from the top).
    pub fn player_cell(&self) -> (i64, i64) {
        self.game.player_cell()
    }

    /// Whether the player carries the gold coin.
    pub fn has_gold(&self) -> bool {
        self.game.has(Item::Gold)
    }

    /// Whether the player carries the key.
    pub fn has_key(&self) -> bool {
        self.game.has(Item::Key)
    }

    /// Whether door `i` (0, 1 or 2, see [`DOORS`](super::DOORS)) is closed; `None` past 2.
    pub fn door_closed(&self, i: usize) -> Option<bool> {
        self.game.door_closed.get(i).copied()
    }

    /// Whether `option` can run now: s ∈ I_o.
    pub fn can_run(&self, option: TreasureOption) -> bool {
        options::can_run(&self.game, option)
    }

    /// The options that can run now, in order.
    pub fn available(&self) -> Vec<TreasureOption> {
        TreasureOption::ALL
            .into_iter()
            .filter(|&o| self.can_run(o))
            .collect()
    }

    /// Runs `option` to its end, frame by frame; `None` (and nothing changes) when it cannot run.
    pub fn run_option(&mut self, option: TreasureOption, rng: &mut dyn Rng) -> Option<OptionRun> {
        options::run(&mut self.game, option, rng)
    }
}

/// The cell index nearest to `v`, a coordinate normalized by `size` pixels.
fn cell_of(v: f64, size: i64) -> i64 {
    (v * size as f64 / CELL as f64).round() as i64
}

impl Environment for Treasure {
    fn state_space(&self) -> &StateSpace {
        &self.space
    }

    fn skills(&self) -> &[Skill] {
        &self.skills
    }

    /// The game's start: the player on the top ladder a few pixels off its centre, the top door
    /// shut and the middle one open, the key and the coin in their places, the bolt locked.
    fn reset(&mut self, rng: &mut dyn Rng) -> State {
        self.game = Game::start(rng);
        self.state()
    }

    /// Places the game in `state`: the player at its pixel (rounded), the handles at their angles
    /// (an angle above 0.15 is up) with the doors they set, the bolt and door 2 as `bolt.locked`
    /// says (above 0.5 locked), the key and the coin in their cells (the start, a bag slot on the
    /// bottom row, or, for the key, used up).
    ///
    /// # Errors
    /// [`pamdp_core::Error::DimensionMismatch`] or [`pamdp_core::Error::NonFinite`] for a
    /// malformed state; [`pamdp_core::Error::InvalidParameter`] for handles that are not one
    /// up and one down (the level couples them) or an item somewhere the game never puts it.
    fn reset_to(&mut self, state: &State) -> pamdp_core::Result<State> {
        self.space.check(state)?;
        let bad = |name: &str, why: &str| {
            pamdp_core::Error::invalid_parameter(name, format!("{state:?}"), why)
        };
        let up = [state[2] > 0.15, state[3] > 0.15];
        if up[0] == up[1] {
            return Err(bad(
                "handle1.angle, handle2.angle",
                "the coupled handles must be one up (> 0.15) and one down",
            ));
        }
        for (i, &a) in state[2..4].iter().enumerate() {
            if !(0.0..=1.0).contains(&a) {
                return Err(bad(STATE_NAMES[2 + i], "an angle must lie in [0, 1]"));
            }
        }
        let key = (cell_of(state[4], WIDTH), cell_of(state[5], HEIGHT));
        let gold = (cell_of(state[7], WIDTH), cell_of(state[8], HEIGHT));
        let slots = [(COLUMNS - 1, ROWS - 1), (COLUMNS - 2, ROWS - 1)];
        if ![KEY_START, KEY_USED, slots[0], slots[1]].contains(&key) {
            return Err(bad("key.x, key.y", "the key is never there"));
        }
        if ![GOLD_START, slots[0], slots[1]].contains(&gold) || key == gold {
            return Err(bad("goldcoin.x, goldcoin.y", "the coin is never there"));
        }
        let locked = state[6] > 0.5;
        let mut bag = Vec::new();
        for slot in slots {
            if key == slot {
                bag.push(Item::Key);
            } else if gold == slot {
                bag.push(Item::Gold);
            }
        }
        let g = &mut self.game;
        g.x = (state[0] * WIDTH as f64).round() as i64;
        g.y = (state[1] * HEIGHT as f64).round() as i64;
        g.handle_up = up;
        g.handle_angle = [state[2], state[3]];
        // Handle 1 up shuts door 0 and opens door 1; the bolt holds door 2.
        g.door_closed = [up[0], !up[0], locked];
        g.bolt_locked = locked;
        g.key = key;
        g.gold = gold;
        g.bag = bag;
        Ok(self.state())
    }

    fn execute(
        &mut self,
        skill: SkillId,
        theta: &[f64],
        rng: &mut dyn Rng,
    ) -> pamdp_core::Result<Step> {
        let option = TreasureOption::from_id(skill)
            .ok_or_else(|| pamdp_core::Error::UnknownSkill(skill.to_string()))?;
        self.skills[skill.index()].check_theta(theta)?;
        Ok(match self.run_option(option, rng) {
            Some(run) => Step {
                next: self.state(),
                reward: run.reward,
                executed: true,
            },
            None => Step {
                next: self.state(),
                reward: 0.0,
                executed: false,
            },
        })
    }

    /// The game's `done`: the coin collected and the player back on the top row
    /// ([`goal_reached`]).
    fn is_terminal(&self, state: &State) -> bool {
        goal_reached(state).unwrap_or(false)
    }
}

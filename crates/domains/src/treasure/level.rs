//! The one level of the Treasure Game: a 14 × 13 grid of 48-pixel cells, the objects standing in
//! it, and how the handles and the bolt work the doors.

/// The side of a cell in pixels (the game's `xscale` and `yscale` are both 48).
pub const CELL: i64 = 48;
/// Cells per row.
pub const COLUMNS: i64 = 14;
/// Rows of cells.
pub const ROWS: i64 = 13;
/// The level's width in pixels: the divisor of x positions in the state.
pub const WIDTH: i64 = COLUMNS * CELL;
/// The level's height in pixels: the divisor of y positions in the state.
pub const HEIGHT: i64 = ROWS * CELL;

/// The layout, row 0 at the top: `/` wall, `L` ladder, space open. Doors stand on open cells and
/// are kept apart ([`DOORS`]), since they open and close.
const LAYOUT: [&[u8; 14]; 13] = [
    b"////L/////////",
    b"/          ///",
    b"//////////L///",
    b"/    /////L///",
    b"/            /",
    b"/////   //////",
    b"/     /      /",
    b"///L//////////",
    b"/  L         /",
    b"/  L      ////",
    b"/  L     /////",
    b"/       //////",
    b"//////////////",
];

/// What occupies a point of the level.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Tile {
    /// Free space: the player walks through it and falls through it.
    Open,
    /// Solid rock; everything outside the level counts as wall too.
    Wall,
    /// A ladder: it holds the player up and can be climbed.
    Ladder,
    /// A closed door: it stops the player like a wall and holds nothing up.
    Door,
}

/// The fixed tile of cell (`cx`, `cy`) before doors are considered; outside the grid, wall.
pub(crate) fn layout_tile(cx: i64, cy: i64) -> Tile {
    if !(0..COLUMNS).contains(&cx) || !(0..ROWS).contains(&cy) {
        return Tile::Wall;
    }
    match LAYOUT[cy as usize][cx as usize] {
        b'/' => Tile::Wall,
        b'L' => Tile::Ladder,
        _ => Tile::Open,
    }
}

/// The three doors' cells, in the game's object order: door 0 in the top corridor, door 1 in the
/// middle corridor, door 2 in front of the treasure.
pub const DOORS: [(i64, i64); 3] = [(9, 1), (9, 4), (10, 8)];
/// Whether each door starts closed.
pub(crate) const DOORS_CLOSED_AT_START: [bool; 3] = [true, false, true];
/// The two handles' cells: handle 1 at the left end of the top corridor, handle 2 at the right
/// end of the middle corridor.
pub const HANDLES: [(i64, i64); 2] = [(1, 1), (12, 4)];
/// Whether each handle starts up.
pub(crate) const HANDLES_UP_AT_START: [bool; 2] = [true, false];
/// The key's cell at the start.
pub const KEY_START: (i64, i64) = (1, 4);
/// The bolt's cell; it starts locked and keeps door 2 shut while locked.
pub const BOLT: (i64, i64) = (1, 11);
/// The gold coin's cell at the start.
pub const GOLD_START: (i64, i64) = (12, 8);
/// Where the key goes once it has been used on the bolt: off the level, cell (−1, −1).
pub const KEY_USED: (i64, i64) = (-1, -1);

/// A thing that a trigger acts on or comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Switch {
    Door(usize),
    Handle(usize),
    Bolt,
}

/// One rule of the level: when `source` takes the value `when`, `target` is set to `value`
/// (for a door, `true` = closed; a handle, `true` = up; the bolt, `true` = locked).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Trigger {
    pub source: Switch,
    pub when: bool,
    pub target: Switch,
    pub value: bool,
}

const fn t(source: Switch, when: bool, target: Switch, value: bool) -> Trigger {
    Trigger {
        source,
        when,
        target,
        value,
    }
}

use Switch::{Bolt, Door, Handle};

/// The level's rules, in the order the game applies them. The two handles are coupled (moving
/// one moves the other) and each handle position opens one of doors 0 and 1 and shuts the other;
/// the bolt holds door 2.
pub(crate) const TRIGGERS: [Trigger; 14] = [
    t(Handle(0), true, Door(0), true),
    t(Handle(0), false, Door(0), false),
    t(Handle(0), true, Door(1), false),
    t(Handle(0), false, Door(1), true),
    t(Handle(0), true, Handle(1), false),
    t(Handle(0), false, Handle(1), true),
    t(Handle(1), false, Door(0), true),
    t(Handle(1), true, Door(0), false),
    t(Handle(1), false, Door(1), false),
    t(Handle(1), true, Door(1), true),
    t(Handle(1), false, Handle(0), true),
    t(Handle(1), true, Handle(0), false),
    t(Bolt, true, Door(2), true),
    t(Bolt, false, Door(2), false),
];

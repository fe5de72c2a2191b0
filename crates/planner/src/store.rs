//! Compact storage of bitset states: one arena of `u64` words and an open-addressing table of
//! `u32` indices into it, so each state costs its words plus about 6 bytes of table.

/// A set of states, each a fixed number of `u64` words, numbered 0, 1, ... in insertion order.
#[derive(Clone, Debug)]
pub struct StateStore {
    words: usize,
    arena: Vec<u64>,
    table: Vec<u32>,
    len: usize,
}

const EMPTY: u32 = u32::MAX;

#[inline]
fn hash(s: &[u64]) -> u64 {
    let mut h: u64 = 0x9e37_79b9_7f4a_7c15;
    for &w in s {
        h = (h ^ w).wrapping_mul(0xff51_afd7_ed55_8ccd);
        h ^= h >> 32;
    }
    h
}

impl StateStore {
    /// An empty store of states of `words` words.
    pub fn new(words: usize) -> Self {
        Self {
            words,
            arena: Vec::new(),
            table: vec![EMPTY; 1024],
            len: 0,
        }
    }

    /// Words per state.
    pub fn words(&self) -> usize {
        self.words
    }

    /// The number of states stored.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether no state is stored.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// State `id`.
    #[inline]
    pub fn get(&self, id: u32) -> &[u64] {
        let i = id as usize * self.words;
        &self.arena[i..i + self.words]
    }

    /// Bytes used by the states and the table.
    pub fn bytes(&self) -> usize {
        self.arena.capacity() * 8 + self.table.capacity() * 4
    }

    fn slot(&self, s: &[u64]) -> (usize, Option<u32>) {
        let mask = self.table.len() - 1;
        let mut i = hash(s) as usize & mask;
        loop {
            let id = self.table[i];
            if id == EMPTY {
                return (i, None);
            }
            if self.get(id) == s {
                return (i, Some(id));
            }
            i = (i + 1) & mask;
        }
    }

    /// The id of `s`, if stored.
    pub fn find(&self, s: &[u64]) -> Option<u32> {
        self.slot(s).1
    }

    /// The id of `s`, inserting it if new; the flag says whether it was new.
    #[inline]
    pub fn insert(&mut self, s: &[u64]) -> (u32, bool) {
        debug_assert_eq!(s.len(), self.words);
        if let [w] = *s {
            // One word: the probe inline, comparing numbers.
            let mask = self.table.len() - 1;
            let mut i = hash(s) as usize & mask;
            loop {
                let id = self.table[i];
                if id == EMPTY {
                    break;
                }
                if self.arena[id as usize] == w {
                    return (id, false);
                }
                i = (i + 1) & mask;
            }
            return self.add(i, s);
        }
        let (slot, found) = self.slot(s);
        if let Some(id) = found {
            return (id, false);
        }
        self.add(slot, s)
    }

    /// Stores new state `s` in table slot `slot` (empty); its id, and `true`.
    fn add(&mut self, slot: usize, s: &[u64]) -> (u32, bool) {
        let id = self.len as u32;
        self.arena.extend_from_slice(s);
        self.table[slot] = id;
        self.len += 1;
        if self.len * 10 > self.table.len() * 7 {
            self.grow();
        }
        (id, true)
    }

    fn grow(&mut self) {
        let size = self.table.len() * 2;
        self.table = vec![EMPTY; size];
        let mask = size - 1;
        for id in 0..self.len as u32 {
            let mut i = hash(self.get(id)) as usize & mask;
            while self.table[i] != EMPTY {
                i = (i + 1) & mask;
            }
            self.table[i] = id;
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;

    #[test]
    fn insert_find_and_grow() {
        let mut st = StateStore::new(2);
        for i in 0..5000u64 {
            let (id, new) = st.insert(&[i, i * 7]);
            assert!(new);
            assert_eq!(id as u64, i);
        }
        assert_eq!(st.len(), 5000);
        for i in 0..5000u64 {
            assert_eq!(st.find(&[i, i * 7]), Some(i as u32));
            assert_eq!(st.insert(&[i, i * 7]), (i as u32, false));
        }
        assert_eq!(st.find(&[1, 1]), None);
        assert_eq!(st.get(42), &[42, 294]);
    }

    /// States of one word take the inline probe; the same ids and lookups.
    #[test]
    fn one_word_states() {
        let mut st = StateStore::new(1);
        for i in 0..5000u64 {
            assert_eq!(st.insert(&[i * 0x9e37]), (i as u32, true));
        }
        for i in 0..5000u64 {
            assert_eq!(st.insert(&[i * 0x9e37]), (i as u32, false));
            assert_eq!(st.find(&[i * 0x9e37]), Some(i as u32));
        }
        assert_eq!(st.find(&[1]), None);
        assert_eq!((st.len(), st.get(7)), (5000, &[7 * 0x9e37][..]));
    }
}

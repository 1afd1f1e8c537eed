//! The FMU states an instance has handed out: each a boxed state blob whose address the host
//! holds as its opaque FMU-state pointer (`fmi2FMUstate`, `fmi3FMUState`), valid until it is
//! freed or the instance is. The one place that turns such an address back into a blob.

use std::collections::HashSet;

/// One handed-out FMU state: the serialized snapshot ([`crate::state_blob`]).
struct SavedState {
    blob: Vec<u8>,
}

/// The live FMU states of one instance; freeing the instance frees them.
#[derive(Debug, Default)]
pub struct SavedStates {
    live: HashSet<usize>,
}

impl SavedStates {
    /// True when `address` is a live state of this instance.
    pub fn contains(&self, address: usize) -> bool {
        address != 0 && self.live.contains(&address)
    }

    /// Puts `blob` into the state at `existing` (a live state of this instance: overwritten)
    /// or, for `existing == 0`, into a new one; its address. `None`, with nothing changed,
    /// when `existing` is another address.
    pub fn store(&mut self, existing: usize, blob: Vec<u8>) -> Option<usize> {
        if self.contains(existing) {
            // SAFETY: a live state of this instance (created below, not yet freed).
            unsafe { (*(existing as *mut SavedState)).blob = blob };
            return Some(existing);
        }
        if existing != 0 {
            return None;
        }
        let p = Box::into_raw(Box::new(SavedState { blob })) as usize;
        self.live.insert(p);
        Some(p)
    }

    /// The blob of the live state at `address`.
    pub fn blob(&self, address: usize) -> Option<&[u8]> {
        if !self.contains(address) {
            return None;
        }
        // SAFETY: a live state of this instance; it lives as long as `self` holds it.
        Some(unsafe { &(*(address as *const SavedState)).blob })
    }

    /// Frees the live state at `address`; false (nothing done) when it is none.
    pub fn free(&mut self, address: usize) -> bool {
        if address == 0 || !self.live.remove(&address) {
            return false;
        }
        // SAFETY: removed from the live set exactly once.
        drop(unsafe { Box::from_raw(address as *mut SavedState) });
        true
    }
}

impl Drop for SavedStates {
    fn drop(&mut self) {
        for p in self.live.drain() {
            // SAFETY: states handed out by this instance and not yet freed.
            drop(unsafe { Box::from_raw(p as *mut SavedState) });
        }
    }
}

#[cfg(test)]
#[allow(clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn states_are_stored_overwritten_freed_and_foreign_addresses_refused() {
        let mut s = SavedStates::default();
        let a = s.store(0, vec![1, 2]).expect("a new state");
        assert_eq!(s.blob(a), Some(&[1u8, 2][..]));
        assert_eq!(s.store(a, vec![3]), Some(a));
        assert_eq!(s.blob(a), Some(&[3u8][..]));
        let b = s.store(0, vec![4]).expect("a second state");
        assert_ne!(a, b);
        assert_eq!(s.store(a ^ 0x10, vec![5]), None);
        assert_eq!(s.blob(0), None);
        assert!(s.free(a));
        assert!(!s.free(a), "freed twice");
        assert_eq!(s.blob(a), None);
        assert_eq!(s.blob(b), Some(&[4u8][..]));
        // `b` is freed with `s`.
    }
}

//! The FMU states an instance handed out and has not freed, found by the
//! address the importer holds: fmi2GetFMUstate / fmi3GetFMUState hand out
//! the address of a boxed snapshot, the other FMU-state functions are
//! given it back. Only an address of this store is ever used, so a stale,
//! foreign or made-up pointer is recognised and refused, never followed;
//! what the instance did not free is freed with it.

use std::collections::HashMap;

/// The FMU states of one instance, by address.
#[derive(Debug)]
pub struct FmuStates<S> {
    states: HashMap<usize, Box<S>>,
}

impl<S> Default for FmuStates<S> {
    fn default() -> Self {
        Self::new()
    }
}

impl<S> FmuStates<S> {
    /// No states.
    pub fn new() -> Self {
        const {
            assert!(
                std::mem::size_of::<S>() > 0,
                "a zero-sized state has no address of its own"
            )
        };
        FmuStates {
            states: HashMap::new(),
        }
    }

    /// Keeps `state` and returns the address to hand out: the box's, which
    /// does not move while the state is kept.
    pub fn insert(&mut self, state: S) -> usize {
        let boxed = Box::new(state);
        let address = &*boxed as *const S as usize;
        self.states.insert(address, boxed);
        address
    }

    /// The state at `address`, if this store handed it out and it is not
    /// freed.
    pub fn get_mut(&mut self, address: usize) -> Option<&mut S> {
        self.states.get_mut(&address).map(|b| &mut **b)
    }

    /// Frees the state at `address`; false if there is none.
    pub fn remove(&mut self, address: usize) -> bool {
        self.states.remove(&address).is_some()
    }

    /// How many states are kept.
    pub fn len(&self) -> usize {
        self.states.len()
    }

    /// Whether no state is kept.
    pub fn is_empty(&self) -> bool {
        self.states.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_addresses_handed_out_are_states() {
        let mut store = FmuStates::new();
        let a = store.insert(vec![1.0]);
        let b = store.insert(vec![2.0, 3.0]);
        assert_ne!(a, b);
        assert_eq!(store.get_mut(a), Some(&mut vec![1.0]));
        store.get_mut(b).unwrap().push(4.0);
        assert_eq!(store.get_mut(b), Some(&mut vec![2.0, 3.0, 4.0]));
        for foreign in [0, 1, a + 1, usize::MAX] {
            assert_eq!(store.get_mut(foreign), None);
            assert!(!store.remove(foreign));
        }
        assert!(store.remove(a));
        assert!(!store.remove(a), "freed once");
        assert_eq!(store.get_mut(a), None);
        assert_eq!(store.len(), 1);
    }

    #[test]
    fn an_address_stays_while_the_store_grows() {
        let mut store = FmuStates::new();
        let first = store.insert(7u64);
        let others: Vec<usize> = (0..1000).map(|k| store.insert(k)).collect();
        assert_eq!(store.get_mut(first), Some(&mut 7));
        assert_eq!(store.get_mut(others[500]), Some(&mut 500));
        assert_eq!(store.len(), 1001);
    }

    #[test]
    fn the_states_left_are_freed_with_the_store() {
        use std::rc::Rc;
        let witness = Rc::new(());
        let mut store = FmuStates::new();
        for _ in 0..3 {
            store.insert(Rc::clone(&witness));
        }
        assert_eq!(Rc::strong_count(&witness), 4);
        drop(store);
        assert_eq!(Rc::strong_count(&witness), 1);
    }
}

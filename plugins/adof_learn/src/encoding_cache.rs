//! The convs' output of recent images, kept per thread for reuse.
//!
//! `EncodingCache`: the convs' output of the latest images, kept per thread, so that an
//! image sent again as the same `Arc` (with other fingers, say) skips the convs and gives
//! the same bits; and each thread's count of encodings computed and reused.

use std::cell::{Cell, RefCell};
use std::sync::{Arc, Weak};

use adof_core::observation::Observation;

/// Images whose encodings each thread keeps; the least recently used one goes first.
pub const KEPT_ENCODINGS: usize = 256;

/// How many image encodings the compiled networks computed and reused on a thread.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct EncodingStatistics {
    /// Images run through the convs.
    pub computed: u64,
    /// Images whose kept encoding stood in for the convs.
    pub reused: u64,
}

impl EncodingStatistics {
    /// The figures since `earlier` (this thread's figures at that time).
    pub fn since(self, earlier: Self) -> Self {
        Self {
            computed: self.computed - earlier.computed,
            reused: self.reused - earlier.reused,
        }
    }
}

/// This thread's figures so far (a batch runs on the thread that asks for it, so the
/// difference around a call is that call's).
pub fn encoding_statistics() -> EncodingStatistics {
    STATISTICS.get()
}

/// One kept encoding. A weak handle on the image keeps its allocation, and so its address,
/// from being reused (without keeping its pixels), so the pointer identifies it.
struct Entry {
    net: u64,
    image: Weak<Observation>,
    encoding: Vec<f32>,
    used: u64,
}

/// A thread's kept encodings ([`Self::with`]).
#[derive(Default)]
pub(crate) struct EncodingCache {
    entries: Vec<Entry>,
    clock: u64,
}

thread_local! {
    static CACHE: RefCell<EncodingCache> = RefCell::default();
    static STATISTICS: Cell<EncodingStatistics> = Cell::default();
}

impl EncodingCache {
    /// Runs `f` on this thread's cache.
    pub(crate) fn with<R>(f: impl FnOnce(&mut Self) -> R) -> R {
        CACHE.with_borrow_mut(f)
    }

    /// The index of the encoding of `image` (this very `Arc`) by network `net`, marked as
    /// used; counted as reused or, when there is none, as computed.
    pub(crate) fn find(&mut self, net: u64, image: &Arc<Observation>) -> Option<usize> {
        self.clock += 1;
        let found = self
            .entries
            .iter()
            .position(|e| e.net == net && std::ptr::eq(e.image.as_ptr(), Arc::as_ptr(image)));
        let mut statistics = STATISTICS.get();
        match found {
            Some(index) => {
                self.entries[index].used = self.clock;
                statistics.reused += 1;
            }
            None => statistics.computed += 1,
        }
        STATISTICS.set(statistics);
        found
    }

    /// The encoding at `index` (from [`Self::find`]).
    pub(crate) fn encoding(&self, index: usize) -> &[f32] {
        &self.entries[index].encoding
    }

    /// Keeps `encoding` of `image` by `net`, in place of the least recently used entry
    /// once [`KEPT_ENCODINGS`] are kept.
    pub(crate) fn insert(&mut self, net: u64, image: &Arc<Observation>, encoding: &[f32]) {
        self.clock += 1;
        let entry = Entry {
            net,
            image: Arc::downgrade(image),
            encoding: encoding.to_vec(),
            used: self.clock,
        };
        if self.entries.len() < KEPT_ENCODINGS {
            self.entries.push(entry);
        } else if let Some(oldest) = self.entries.iter_mut().min_by_key(|e| e.used) {
            *oldest = entry;
        }
    }
}

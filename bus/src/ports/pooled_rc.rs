//! A single-threaded reference-counted cell whose memory is recycled through a per-thread
//! free list: iceoryx2's thread-safety policy for quadloop's service flavour
//! ([`super::iox_service::Quadloop`]).
//!
//! iceoryx2 0.10 wraps every loaned sample's bookkeeping in one new reference-counted cell
//! (`ChunkMutSharedState::new`, behind `loan_uninit` and `send_copy`), made by the
//! service's `ArcThreadSafetyPolicy`. Its stock policy, `SingleThreaded`, is an `Rc`: one heap
//! allocation a published sample, in every tick of every role. [`PooledRc`] is that `Rc`, with
//! one difference: the block of a cell that dies goes onto a free list of its size class, and
//! the next cell of that class takes it from there. Only the first cells of a class reach the
//! allocator, while the ports are made; a steady loop of loans and sends takes the same few
//! blocks round and round and allocates nothing (`tests/tests/no_alloc_tick.rs` counts it).
//!
//! Like `Rc` it is neither `Send` nor `Sync`, so a cell is made and dropped on one thread,
//! and the free lists are per thread: no lock, no atomic. Blocks still on a list when their
//! thread ends go back to the allocator.

use core::alloc::Layout;
use core::cell::Cell;
use core::fmt::{self, Debug};
use core::marker::PhantomData;
use core::ops::Deref;
use core::ptr::NonNull;
use iceoryx2_bb_elementary_traits::testing::abandonable::Abandonable;
use iceoryx2_cal::arc_sync_policy::{ArcSyncPolicy, ArcSyncPolicyCreationError, LockGuard};

/// The value and its strong count, in one pooled block.
struct Counted<T> {
    strong: Cell<usize>,
    value: T,
}

/// A shared, immutable `T` that returns its block to this thread's free list when the last
/// clone is dropped.
pub struct PooledRc<T> {
    cell: NonNull<Counted<T>>,
    // owns a Counted<T>, and like Rc is neither Send nor Sync (NonNull is neither)
    _owns: PhantomData<Counted<T>>,
}

impl<T> PooledRc<T> {
    /// Moves `value` into a block from this thread's free list (or, if the list of its size
    /// class is empty, a new one). None when the allocator has no memory.
    pub fn try_new(value: T) -> Option<Self> {
        let block = free_list::take(Layout::new::<Counted<T>>())?.cast::<Counted<T>>();
        // SAFETY: the block is fresh or recycled, unaliased, and fits the layout of Counted<T>.
        unsafe {
            block.as_ptr().write(Counted {
                strong: Cell::new(1),
                value,
            })
        };
        Some(Self {
            cell: block,
            _owns: PhantomData,
        })
    }

    fn counted(&self) -> &Counted<T> {
        // SAFETY: the block lives while any clone does (strong ≥ 1).
        unsafe { self.cell.as_ref() }
    }

    /// How many clones share the value.
    pub fn strong_count(&self) -> usize {
        self.counted().strong.get()
    }
}

impl<T> Deref for PooledRc<T> {
    type Target = T;
    fn deref(&self) -> &T {
        &self.counted().value
    }
}

impl<T> Clone for PooledRc<T> {
    fn clone(&self) -> Self {
        let strong = &self.counted().strong;
        // as Rc does: a count that would overflow is a leak gone wild, not a state to go on in
        let Some(more) = strong.get().checked_add(1) else {
            std::process::abort()
        };
        strong.set(more);
        Self {
            cell: self.cell,
            _owns: PhantomData,
        }
    }
}

impl<T> Drop for PooledRc<T> {
    fn drop(&mut self) {
        let strong = &self.counted().strong;
        let left = strong.get() - 1;
        strong.set(left);
        if left == 0 {
            // SAFETY: this was the last clone: nobody else can reach the value or the block.
            unsafe {
                core::ptr::drop_in_place(&mut (*self.cell.as_ptr()).value);
                free_list::give(Layout::new::<Counted<T>>(), self.cell.cast());
            }
        }
    }
}

impl<T: Debug> Debug for PooledRc<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        Debug::fmt(&**self, f)
    }
}

impl<T: Abandonable> Abandonable for PooledRc<T> {
    /// As iceoryx2's `SingleThreaded` does: the last clone abandons the value (and its block
    /// stays with it); any other clone only lets go of its share.
    unsafe fn abandon_in_place(this: NonNull<Self>) {
        // SAFETY: the caller passes a valid PooledRc that is not used afterwards.
        let this = unsafe { this.as_ref() };
        if this.strong_count() == 1 {
            // SAFETY: the last clone: the value is ours alone to abandon.
            unsafe { T::abandon_in_place(NonNull::from(&mut (*this.cell.as_ptr()).value)) };
        } else {
            this.counted().strong.set(this.strong_count() - 1);
        }
    }
}

/// Access to a [`PooledRc`]'s value for as long as the cell is borrowed.
pub struct PooledGuard<'parent, T> {
    value: &'parent T,
}

impl<T> Deref for PooledGuard<'_, T> {
    type Target = T;
    fn deref(&self) -> &T {
        self.value
    }
}

impl<'parent, T: Send + Abandonable> LockGuard<'parent, T> for PooledGuard<'parent, T> {}

impl<T: Send + Debug + Abandonable> ArcSyncPolicy<T> for PooledRc<T> {
    type LockGuard<'parent>
        = PooledGuard<'parent, T>
    where
        Self: 'parent,
        T: 'parent;

    fn new(value: T) -> Result<Self, ArcSyncPolicyCreationError> {
        Self::try_new(value).ok_or(ArcSyncPolicyCreationError::InsufficientResources)
    }

    /// Single-threaded: there is nothing to lock, only a value to lend.
    fn lock(&self) -> Self::LockGuard<'_> {
        PooledGuard { value: self }
    }
}

/// This thread's free blocks, by size class.
mod free_list {
    use super::*;

    /// Blocks are 16 B · 2^class, up to 4 KiB, aligned to a cache line; a layout outside
    /// that goes to the allocator as it is.
    const CLASSES: usize = 9;
    const SMALLEST: usize = 16;
    const BLOCK_ALIGN: usize = 64;

    /// A free block's first word: the next free block of its class.
    struct FreeBlock {
        next: *mut FreeBlock,
    }

    struct FreeLists {
        heads: [Cell<*mut FreeBlock>; CLASSES],
    }

    impl Drop for FreeLists {
        fn drop(&mut self) {
            for (class, head) in self.heads.iter().enumerate() {
                let mut block = head.replace(core::ptr::null_mut());
                while !block.is_null() {
                    // SAFETY: every block on list `class` was allocated with block_layout(class)
                    // and is owned by the list alone.
                    unsafe {
                        let next = (*block).next;
                        std::alloc::dealloc(block.cast(), block_layout(class));
                        block = next;
                    }
                }
            }
        }
    }

    thread_local! {
        static FREE: FreeLists = const {
            FreeLists { heads: [const { Cell::new(core::ptr::null_mut()) }; CLASSES] }
        };
    }

    fn class_of(layout: Layout) -> Option<usize> {
        if layout.align() > BLOCK_ALIGN {
            return None;
        }
        let class = layout
            .size()
            .max(SMALLEST)
            .next_power_of_two()
            .trailing_zeros()
            - SMALLEST.trailing_zeros();
        (class < CLASSES as u32).then_some(class as usize)
    }

    fn block_layout(class: usize) -> Layout {
        // cannot fail: a power of two of at most 4 KiB, aligned to 64
        Layout::from_size_align(SMALLEST << class, BLOCK_ALIGN).expect("a block layout")
    }

    /// A block that fits `layout`: a free one of its class, else a new one.
    pub(super) fn take(layout: Layout) -> Option<NonNull<u8>> {
        let Some(class) = class_of(layout) else {
            // SAFETY: Counted<T> always has a non-zero size (it holds a count).
            return NonNull::new(unsafe { std::alloc::alloc(layout) });
        };
        let recycled = FREE
            .try_with(|lists| {
                let head = lists.heads[class].get();
                if !head.is_null() {
                    // SAFETY: a block on the list is free and starts with its FreeBlock.
                    lists.heads[class].set(unsafe { (*head).next });
                }
                head
            })
            .unwrap_or(core::ptr::null_mut());
        NonNull::new(recycled.cast::<u8>())
            // SAFETY: block layouts have a non-zero size.
            .or_else(|| NonNull::new(unsafe { std::alloc::alloc(block_layout(class)) }))
    }

    /// Returns a block that [`take`] gave for `layout`: onto the free list of its class, or
    /// to the allocator while this thread is being torn down.
    ///
    /// # Safety
    /// `block` came from `take(layout)` on this thread and nothing uses it any more.
    pub(super) unsafe fn give(layout: Layout, block: NonNull<u8>) {
        let Some(class) = class_of(layout) else {
            // SAFETY: allocated by take with this very layout.
            return unsafe { std::alloc::dealloc(block.as_ptr(), layout) };
        };
        let freed = block.as_ptr().cast::<FreeBlock>();
        let kept = FREE.try_with(|lists| {
            // SAFETY: the block is at least 16 B and 64-aligned, and ours alone now.
            unsafe {
                freed.write(FreeBlock {
                    next: lists.heads[class].get(),
                })
            };
            lists.heads[class].set(freed);
        });
        if kept.is_err() {
            // SAFETY: a block of this class was allocated with block_layout(class).
            unsafe { std::alloc::dealloc(block.as_ptr(), block_layout(class)) };
        }
    }

    #[cfg(test)]
    pub(super) fn free_blocks(layout: Layout) -> usize {
        let Some(class) = class_of(layout) else {
            return 0;
        };
        FREE.with(|lists| {
            let mut n = 0;
            let mut block = lists.heads[class].get();
            while !block.is_null() {
                n += 1;
                // SAFETY: blocks on a list start with their FreeBlock.
                block = unsafe { (*block).next };
            }
            n
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::rc::Rc;

    #[derive(Debug)]
    struct Loud {
        id: u32,
        drops: Rc<Cell<u32>>,
    }
    impl Drop for Loud {
        fn drop(&mut self) {
            self.drops.set(self.drops.get() + 1);
        }
    }

    #[test]
    fn clones_share_one_value_and_the_last_one_drops_it() {
        let drops = Rc::new(Cell::new(0));
        let a = PooledRc::try_new(Loud {
            id: 7,
            drops: drops.clone(),
        })
        .unwrap();
        let b = a.clone();
        assert_eq!(a.strong_count(), 2);
        assert_eq!(b.id, 7);
        drop(a);
        assert_eq!((b.strong_count(), drops.get()), (1, 0));
        drop(b);
        assert_eq!(drops.get(), 1);
    }

    #[test]
    fn a_dead_cell_s_block_is_the_next_cell_s() {
        let layout = Layout::new::<Counted<[u64; 5]>>();
        let first = PooledRc::try_new([1u64; 5]).unwrap();
        let address = first.cell.as_ptr() as usize;
        let free_before = free_list::free_blocks(layout);
        drop(first);
        assert_eq!(free_list::free_blocks(layout), free_before + 1);
        let second = PooledRc::try_new([2u64; 5]).unwrap();
        assert_eq!(second.cell.as_ptr() as usize, address);
        assert_eq!(*second, [2u64; 5]);
        assert_eq!(free_list::free_blocks(layout), free_before);
    }

    #[test]
    fn values_too_big_or_too_aligned_for_a_class_bypass_the_lists() {
        #[repr(align(128))]
        #[derive(Debug, PartialEq)]
        struct Aligned(u8);
        let big = PooledRc::try_new([3u8; 8192]).unwrap();
        let aligned = PooledRc::try_new(Aligned(9)).unwrap();
        assert_eq!((big[8191], &*aligned), (3, &Aligned(9)));
        assert_eq!(aligned.cell.as_ptr() as usize % 128, 0);
    }

    #[test]
    fn each_thread_recycles_its_own_blocks_and_frees_them_when_it_ends() {
        let layout = Layout::new::<Counted<[u64; 3]>>();
        let on_the_thread = std::thread::spawn(move || {
            let cells: Vec<_> = (0..5)
                .map(|i| PooledRc::try_new([i as u64; 3]).unwrap())
                .collect();
            drop(cells);
            let kept = free_list::free_blocks(layout);
            let again = PooledRc::try_new([9u64; 3]).unwrap();
            (kept, free_list::free_blocks(layout), again[2])
        })
        .join()
        .unwrap();
        // five blocks went onto that thread's list, one came back off it; the list itself
        // went back to the allocator with the thread (a leak would show under valgrind)
        assert_eq!(on_the_thread, (5, 4, 9));
    }

    #[test]
    fn blocks_are_aligned_for_their_value() {
        let cells: Vec<_> = (0..4u128).map(|v| PooledRc::try_new(v).unwrap()).collect();
        for (v, cell) in cells.iter().enumerate() {
            assert_eq!(**cell, v as u128);
            assert_eq!(cell.cell.as_ptr() as usize % align_of::<Counted<u128>>(), 0);
        }
    }
}

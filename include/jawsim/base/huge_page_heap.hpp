#pragma once
/// \file huge_page_heap.hpp
/// The process heap on transparent huge pages, for processes that touch tens of
/// megabytes once: a jawsim run and its mesh-import child.
///
/// Why: on the paravirtualised machines jawsim is measured on, a page fault costs about
/// 10 us, and a fresh process faults in every 4 KB page it touches. A chew.json run
/// touched about 6000 pages (the face builder's vectors, the Newton matrix and its
/// ordering, CHOLMOD's work space, the rig's shapes), 60 ms of its 0.7 s of CPU. With
/// 2 MB pages the same memory takes a few dozen faults.
///
/// How: glibc grows its heap with brk and does not advise it, and it maps large blocks
/// (and unmaps them when freed) outside the heap. So large blocks are kept in the heap
/// (M_MMAP_THRESHOLD at its 32 MB maximum), the heap is grown once by 64 MB (M_TOP_PAD,
/// forced by one allocation larger than the free top), the whole [heap] mapping is
/// advised MADV_HUGEPAGE, and nothing is trimmed off it again (M_TRIM_THRESHOLD 1 GB):
/// memory a phase frees is reused by the next without faulting. Where the kernel allows
/// no transparent huge pages ("never"), only the reuse remains. The cost: the resident
/// size rounds up to whole 2 MB pages of the heap touched (a few MB).

namespace jawsim {

/// Sets glibc's allocator as above and advises the current heap. Call early, before
/// the memory it is for is allocated; calling it again advises the heap as it is then.
void put_heap_on_huge_pages();

}  // namespace jawsim

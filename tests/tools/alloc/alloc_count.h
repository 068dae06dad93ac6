/* Allocation counter for the allocation audit: every call gripd code makes to
 * the C allocator, counted through the linker's --wrap (tests/tools/alloc). */
#ifndef GRIPD_ALLOC_COUNT_H
#define GRIPD_ALLOC_COUNT_H

struct alloc_counts {
	unsigned long malloc_calls, calloc_calls, realloc_calls, free_calls;
	unsigned long posix_memalign_calls, aligned_alloc_calls;
};

/* Zero every counter. */
void alloc_count_reset(void);
/* The counters since the last reset. */
struct alloc_counts alloc_count_get(void);
/* Sum of all of them: any call at all, free included, is a heap touch. */
unsigned long alloc_count_total(void);

#endif

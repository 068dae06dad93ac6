/* The allocation counter: __wrap_X for each allocator entry point X, linked
 * with -Wl,--wrap=X so that every reference to X in the objects and static
 * libraries of the test program (libgripd.a included) lands here first.
 * Calls made inside shared libraries (libc, cmocka) are not redirected: the
 * audit covers gripd's own code, which is what must not allocate.
 *
 * Under AddressSanitizer: ASan interposes malloc and friends at run time by
 * symbol name.  __real_malloc is the undefined symbol malloc, so it binds to
 * ASan's interceptor as any call would; the wrapper counts and forwards, and
 * ASan still sees (and checks) every allocation.  The audit is therefore the
 * same in the sanitizer build. */
#include "alloc_count.h"

#include <stdatomic.h>
#include <stddef.h>

void *__real_malloc(size_t size);
void *__real_calloc(size_t nmemb, size_t size);
void *__real_realloc(void *ptr, size_t size);
void __real_free(void *ptr);
int __real_posix_memalign(void **memptr, size_t alignment, size_t size);
void *__real_aligned_alloc(size_t alignment, size_t size);

void *__wrap_malloc(size_t size);
void *__wrap_calloc(size_t nmemb, size_t size);
void *__wrap_realloc(void *ptr, size_t size);
void __wrap_free(void *ptr);
int __wrap_posix_memalign(void **memptr, size_t alignment, size_t size);
void *__wrap_aligned_alloc(size_t alignment, size_t size);

/* Atomic so that a test with threads counts every call too. */
static atomic_ulong n_malloc, n_calloc, n_realloc, n_free, n_posix_memalign, n_aligned_alloc;

void *__wrap_malloc(size_t size)
{
	atomic_fetch_add_explicit(&n_malloc, 1, memory_order_relaxed);
	return __real_malloc(size);
}

void *__wrap_calloc(size_t nmemb, size_t size)
{
	atomic_fetch_add_explicit(&n_calloc, 1, memory_order_relaxed);
	return __real_calloc(nmemb, size);
}

void *__wrap_realloc(void *ptr, size_t size)
{
	atomic_fetch_add_explicit(&n_realloc, 1, memory_order_relaxed);
	return __real_realloc(ptr, size);
}

void __wrap_free(void *ptr)
{
	atomic_fetch_add_explicit(&n_free, 1, memory_order_relaxed);
	__real_free(ptr);
}

int __wrap_posix_memalign(void **memptr, size_t alignment, size_t size)
{
	atomic_fetch_add_explicit(&n_posix_memalign, 1, memory_order_relaxed);
	return __real_posix_memalign(memptr, alignment, size);
}

void *__wrap_aligned_alloc(size_t alignment, size_t size)
{
	atomic_fetch_add_explicit(&n_aligned_alloc, 1, memory_order_relaxed);
	return __real_aligned_alloc(alignment, size);
}

void alloc_count_reset(void)
{
	atomic_store(&n_malloc, 0);
	atomic_store(&n_calloc, 0);
	atomic_store(&n_realloc, 0);
	atomic_store(&n_free, 0);
	atomic_store(&n_posix_memalign, 0);
	atomic_store(&n_aligned_alloc, 0);
}

struct alloc_counts alloc_count_get(void)
{
	struct alloc_counts c = {
		.malloc_calls = atomic_load(&n_malloc),
		.calloc_calls = atomic_load(&n_calloc),
		.realloc_calls = atomic_load(&n_realloc),
		.free_calls = atomic_load(&n_free),
		.posix_memalign_calls = atomic_load(&n_posix_memalign),
		.aligned_alloc_calls = atomic_load(&n_aligned_alloc),
	};
	return c;
}

unsigned long alloc_count_total(void)
{
	const struct alloc_counts c = alloc_count_get();
	return c.malloc_calls + c.calloc_calls + c.realloc_calls + c.free_calls +
	       c.posix_memalign_calls + c.aligned_alloc_calls;
}

"""19 — The lookup-surface cache: the first ``Fis.surface()`` on a machine tabulates the
system on all cores and stores the table in the user cache directory; later calls, in this
process or another, read it back in milliseconds. The key is the system's content, the
resolution, the method and a format version: change a rule and it is a new table. A
corrupt or foreign cache file is ignored and rebuilt.

``PRP3_CACHE_DIR`` moves the cache, ``PRP3_NO_CACHE=1`` turns it off.
"""

import time

import prp3

print("cache directory:", prp3.fuzzy.surface_cache_dir())
fis = prp3.paper.fis()

start = time.perf_counter()
surface = fis.surface(301)  # measured error, as Fis.surface() does by default
first = time.perf_counter() - start
start = time.perf_counter()
again = fis.surface(301)
second = time.perf_counter() - start
print(f"{surface}: first call {first:.3f} s (tabulated, or read from disk), second {second * 1e3:.2f} ms (memory)")
assert (again.values == surface.values).all()

# Without the error survey (a quarter of the work on a cold cache), max_error is NaN; a
# cached measured table of the same grid would serve this request too.
quick = fis.surface(251, measure_error=False)
print("max_error without the survey:", quick.max_error)

# Another system is another entry: the corrected table 2 gives other values.
other = prp3.paper.fis("corrected").surface(301)
print("corrected rules differ somewhere:", bool((other.values != surface.values).any()))

// Runs an async function over a list with at most `limit` calls in flight (the browser keeps six
// connections per host; more in flight would only queue inside it). Results keep the list's
// order; a failed call gives {error} in its place instead of failing the rest.
export async function mapPool(items, limit, fn, onEach = null) {
  const out = new Array(items.length);
  let next = 0;
  async function worker() {
    while (next < items.length) {
      const k = next++;
      try {
        out[k] = await fn(items[k], k);
      } catch (error) {
        out[k] = { error };
      }
      if (onEach) onEach(k, out[k]);
    }
  }
  await Promise.all(Array.from({ length: Math.min(limit, items.length) }, worker));
  return out;
}

// Opening a run's page: its document and, for a stored run, its samples and events. Asked for one
// after the other, the document's round trip comes before the samples' first byte on every open;
// so the router asks for all three at once, before it knows whether the run has finished.
//
// The three answers are snapshots the server took in an order nobody chose. A run that finished
// between them can come with a document that says "finished" and samples or events that miss its
// last rows. The rule, then: an early answer is used only if it is complete by the document's own
// count (the document says the run is finished, and its `samples` and `events` equal the rows and
// events received); a stored run's rows and events never change after it has finished, so equal
// counts mean equal data. Anything else (a count that differs, a failed or aborted request) is
// asked for again, after the document, as it was before. A run that is still running is watched
// over its live stream, and the early requests are aborted.
import { api, isFinished } from './api.js';

// Starts the three requests for run `id`. run: the document (a promise, as api.run gives it);
// samples, events: promises that always resolve, to {value} or {error}; abort(): stops the
// samples and events requests (the document's is left alone).
export function requestRunOpen(id, client = api) {
  const ctl = new AbortController();
  const settled = (p) => p.then((value) => ({ value }), (error) => ({ error }));
  const run = client.run(id);
  // the page that takes the requests over reads the document's failure; a route left before the
  // page was made must not leave it unhandled
  let doc = null;
  run.then((d) => { doc = d; }, () => {});
  // the document is usually in before the first record batch: its count sizes the columns
  const expectedRows = () => (doc && isFinished(doc.status) ? doc.samples : undefined);
  return {
    run,
    samples: settled(client.storedSamples(id, undefined, { signal: ctl.signal, expectedRows })),
    events: settled(client.events(id, { signal: ctl.signal })),
    abort: () => ctl.abort(),
  };
}

// Whether early answers of a run page can stand for run `run` (its finished document).
export function earlyAnswersFit(run, samples, events) {
  if (!isFinished(run.status)) return { samples: false, events: false };
  const samplesFit = !!samples && 'value' in samples && Number.isInteger(run.samples) && samples.value.length === run.samples;
  const eventsFit = !!events && 'value' in events && Number.isInteger(run.events) && events.value.length === run.events;
  return { samples: samplesFit, events: eventsFit };
}

// [store, events] of the finished run `run` (its document): the early answers of requestRunOpen
// where they are complete, new requests for the rest. early may be null (nothing was asked yet).
// A failure of the events is an empty list (the page shows the run without markers), a failure of
// the samples is thrown.
export async function storedRunData(id, run, early, client = api) {
  const [samples, events] = early ? await Promise.all([early.samples, early.events]) : [null, null];
  const fit = earlyAnswersFit(run, samples, events);
  return Promise.all([
    fit.samples ? samples.value : client.storedSamples(id, undefined, { expectedRows: run.samples }),
    fit.events ? events.value : client.events(id).catch(() => []),
  ]);
}

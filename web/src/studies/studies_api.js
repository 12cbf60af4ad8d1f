// The REST calls of the Studies pages (api/openapi.json, studies): thin wrappers over api.js's
// request, which handles problem+json and the bearer token.
import { request, buildQuery } from '../api.js';

const path = (id, rest = '') => `/api/studies/${encodeURIComponent(id)}${rest}`;

// The rows the views ask for per members page (the route allows up to 100 000): a 1 000-member
// study in one response; they follow next_cursor until the study is read whole.
const PAGE_ALL = 10000;

export const studiesApi = {
  list: async (filters) => {
    const doc = await request('GET', `/api/studies${buildQuery(filters)}`);
    return { studies: (doc && (doc.studies || doc.items)) || [], next_cursor: (doc && doc.next_cursor) || null };
  },
  get: (id) => request('GET', path(id)),
  submit: (body) => request('POST', '/api/studies', body),
  // {members: N} of a study that would be made; a 422 names the field exactly as a submit would.
  dryRun: (body) => request('POST', '/api/studies?dry_run=true', body),
  cancel: (id) => request('POST', path(id, '/cancel')),
  remove: (id) => request('DELETE', path(id)),
  // {columns, rows, next_cursor}; query: {sort, order, limit, cursor}.
  members: (id, query) => request('GET', path(id, `/members${buildQuery({ format: 'json', ...query })}`)),
  // Every member row, sorted by member index: {columns, rows}.
  async allMembers(id) {
    let cursor = null;
    let columns = [];
    const rows = [];
    do {
      const page = await this.members(id, { sort: 'member', order: 'asc', limit: PAGE_ALL, cursor });
      columns = page.columns || columns;
      rows.push(...(page.rows || []));
      cursor = page.next_cursor || null;
    } while (cursor);
    return { columns, rows };
  },
  // One member's path for the overlay: the two channels, every `every`-th row.
  path: (runId, channels, every) => request('GET', `/api/runs/${encodeURIComponent(runId)}/samples${buildQuery({ format: 'json', channels: ['t', ...channels].join(','), every })}`),
};

// The demo server answers byte ranges, as media elements ask for them to seek.
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { after, before, test } from 'node:test';

import { startServer } from '../../tools/serve.mjs';
import { modelPath } from './helpers.mjs';

let server, whole;
before(async () => {
  server = await startServer({ port: 0, model: modelPath });
  whole = readFileSync(modelPath);
});
after(() => server?.close());

const get = (range) => fetch(`${server.url}/models/grid-s1.mpm`, { headers: range ? { range } : {} });

test('a whole file says it accepts ranges', async () => {
  const r = await get();
  assert.equal(r.status, 200);
  assert.equal(r.headers.get('accept-ranges'), 'bytes');
  assert.deepEqual(Buffer.from(await r.arrayBuffer()), whole);
});

test('byte ranges: from-to, from to the end, the last n bytes, and one past the end refused', async () => {
  const n = whole.length;
  for (const [range, from, to] of [['bytes=0-9', 0, 9], [`bytes=${n - 4}-`, n - 4, n - 1], ['bytes=-5', n - 5, n - 1], [`bytes=10-${n + 100}`, 10, n - 1]]) {
    const r = await get(range);
    assert.equal(r.status, 206, range);
    assert.equal(r.headers.get('content-range'), `bytes ${from}-${to}/${n}`, range);
    assert.deepEqual(Buffer.from(await r.arrayBuffer()), whole.subarray(from, to + 1), range);
  }
  const r = await get(`bytes=${n}-`);
  assert.equal(r.status, 416);
  assert.equal(r.headers.get('content-range'), `bytes */${n}`);
});

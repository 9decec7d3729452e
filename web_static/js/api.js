// Talking to gsd: JSON and binary GETs, token-authorised POSTs, and the event stream with a
// reconnect of our own (EventSource gives up for good on a non-200 answer, e.g. the 503 gsd
// sends when too many streams are open, or while a restarted gsd is not listening yet).

export const API = '/api/v1';

export class HttpError extends Error {
  constructor(status, body) {
    super(body && body.error ? body.error : `HTTP ${status}`);
    this.status = status;
    this.field = body && body.field ? body.field : '';
  }
}

async function errorBody(res) {
  try {
    return await res.json();
  } catch {
    return null;
  }
}

export async function getJson(path) {
  const res = await fetch(API + path, { cache: 'no-store' });
  if (!res.ok) throw new HttpError(res.status, await errorBody(res));
  return res.json();
}

export async function getBinary(path) {
  const res = await fetch(API + path, { cache: 'no-store' });
  if (!res.ok) throw new HttpError(res.status, await errorBody(res));
  return res.arrayBuffer();
}

export async function postWithToken(path, token) {
  const res = await fetch(API + path, {
    method: 'POST',
    headers: { Authorization: `Bearer ${token}`, 'Content-Type': 'application/json' },
    body: '{}',
  });
  const body = await errorBody(res);
  if (!res.ok) throw new HttpError(res.status, body);
  return body;
}

// One live stream; `handlers` maps event type -> fn(data, id). onState(state) is told
// 'connecting' | 'live' | 'reconnecting'; onOpen(reconnected) lets the page resynchronise.
export class EventStream {
  constructor(handlers, { onState = () => {}, onOpen = () => {} } = {}) {
    this.handlers = handlers;
    this.onState = onState;
    this.onOpen = onOpen;
    this.source = null;
    this.everOpened = false;
    this.retryMs = 500;
    this.timer = null;
    this.count = 0;
    this.live = false;
    this.lastEventAt = 0;
  }

  start() {
    this.connect();
  }

  connect() {
    clearTimeout(this.timer);
    this.onState(this.everOpened ? 'reconnecting' : 'connecting');
    const es = new EventSource(API + '/events');
    this.source = es;
    es.onopen = () => {
      this.retryMs = 500;
      const reconnected = this.everOpened;
      this.everOpened = true;
      this.live = true;
      this.onState('live');
      this.onOpen(reconnected);
    };
    es.onerror = () => {
      if (this.source !== es) return;
      this.live = false;
      this.onState('reconnecting');
      if (es.readyState === EventSource.CLOSED) this.scheduleReconnect();
      // CONNECTING: the browser retries by itself (and sends Last-Event-ID).
    };
    for (const [type, fn] of Object.entries(this.handlers)) {
      es.addEventListener(type, (ev) => {
        this.count += 1;
        this.lastEventAt = performance.now();
        let data;
        try {
          data = JSON.parse(ev.data);
        } catch {
          return;  // a malformed event is skipped, not fatal
        }
        fn(data, ev.lastEventId);
      });
    }
  }

  scheduleReconnect() {
    if (this.source) this.source.close();
    this.source = null;
    const delay = this.retryMs;
    this.retryMs = Math.min(this.retryMs * 2, 8000);
    this.timer = setTimeout(() => this.connect(), delay);
  }
}

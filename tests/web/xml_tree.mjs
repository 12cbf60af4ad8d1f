// A small XML well-formedness check for the SVG tests: elements nest and close, attributes are
// name="value" once each, text and values hold no raw '<' or a '&' outside an entity. Returns
// the tree ({name, attrs, children, text}) so a test can read the paths back; throws on the first
// problem with its offset. Enough for what plot_svg.js writes (no CDATA, comments or DTD).
const NAME = /^[A-Za-z_][\w.:-]*/;
const ENTITY = /^&(lt|gt|amp|quot|apos|#\d+|#x[0-9a-fA-F]+);/;

function checkText(s, at) {
  for (let k = 0; k < s.length; k++) {
    if (s[k] === '<') throw new Error(`raw '<' at ${at + k}`);
    if (s[k] === '&' && !ENTITY.test(s.slice(k))) throw new Error(`bare '&' at ${at + k}`);
  }
}

const unescape = (s) => s.replace(/&(lt|gt|amp|quot|apos);/g, (_, e) => ({ lt: '<', gt: '>', amp: '&', quot: '"', apos: "'" })[e]);

function readAttrs(body, at) {
  const attrs = {};
  let rest = body;
  for (;;) {
    rest = rest.replace(/^\s+/, '');
    if (!rest) return attrs;
    const name = NAME.exec(rest);
    if (!name) throw new Error(`bad attribute near ${at}: ${rest.slice(0, 20)}`);
    const m = /^\s*=\s*(["'])([^"'<]*)\1/.exec(rest.slice(name[0].length));
    if (!m) throw new Error(`attribute ${name[0]} without a quoted value near ${at}`);
    if (name[0] in attrs) throw new Error(`attribute ${name[0]} twice near ${at}`);
    checkText(m[2], at);
    attrs[name[0]] = unescape(m[2]);
    rest = rest.slice(name[0].length + m[0].length);
  }
}

export function parseXml(xml) {
  const root = { name: '#document', attrs: {}, children: [], text: '' };
  const stack = [root];
  let i = 0;
  while (i < xml.length) {
    const lt = xml.indexOf('<', i);
    const chunk = xml.slice(i, lt < 0 ? xml.length : lt);
    checkText(chunk, i);
    stack[stack.length - 1].text += unescape(chunk);
    if (lt < 0) break;
    const gt = xml.indexOf('>', lt);
    if (gt < 0) throw new Error(`unclosed tag at ${lt}`);
    const inner = xml.slice(lt + 1, gt);
    if (inner.startsWith('/')) {
      const name = inner.slice(1).trim();
      const open = stack.pop();
      if (!open || open.name !== name) throw new Error(`</${name}> closes <${open && open.name}> at ${lt}`);
    } else {
      const selfClosing = inner.endsWith('/');
      const body = selfClosing ? inner.slice(0, -1) : inner;
      const name = NAME.exec(body);
      if (!name) throw new Error(`bad tag name at ${lt}`);
      const el = { name: name[0], attrs: readAttrs(body.slice(name[0].length), lt), children: [], text: '' };
      stack[stack.length - 1].children.push(el);
      if (!selfClosing) stack.push(el);
    }
    i = gt + 1;
  }
  if (stack.length !== 1) throw new Error(`<${stack[stack.length - 1].name}> is never closed`);
  if (root.children.length !== 1) throw new Error(`${root.children.length} root elements`);
  return root.children[0];
}

// Every element of a tree (depth first) for which pred holds.
export function findAll(el, pred, out = []) {
  if (pred(el)) out.push(el);
  for (const c of el.children) findAll(c, pred, out);
  return out;
}

// The points of a path's d ("M x y L x y ...") as [[x, y], ...] per piece.
export function pathPieces(d) {
  const pieces = [];
  for (const m of d.matchAll(/([ML])(-?[\d.]+(?:e-?\d+)?) (-?[\d.]+(?:e-?\d+)?)/g)) {
    if (m[1] === 'M') pieces.push([]);
    pieces[pieces.length - 1].push([Number(m[2]), Number(m[3])]);
  }
  return pieces;
}

// PNG and SVG download of a plot: two small buttons beside it. The SVG is written from the plot's
// data (plot_svg.js); the PNG is that SVG rasterized at twice its size, so both files show the
// same axes, labels and legend whatever drew the plot on screen (uPlot, a canvas, inline SVG).
import { plotSvg } from './plot_svg.js';
import { h, toast } from './dom.js';

// What a file is called: "r_1715_00a1b2-position-x-y.svg" from ("r_1715_00a1b2", "Position
// (x, y)", "svg"). Pure.
export function fileName(prefix, title, ext) {
  const slug = (s) => String(s || '').toLowerCase().replace(/\[[^\]]*\]/g, '').replace(/[^a-z0-9._]+/g, '-').replace(/^-+|-+$/g, '');
  const base = [slug(prefix), slug(title)].filter(Boolean).join('-').slice(0, 100).replace(/-+$/, '') || 'plot';
  return `${base}.${ext}`;
}

function save(blob, name) {
  const a = h('a', { href: URL.createObjectURL(blob), download: name, hidden: true });
  document.body.append(a);
  a.click();
  a.remove();
  // the download has its own copy once started
  setTimeout(() => URL.revokeObjectURL(a.href), 10000);
}

// The SVG text drawn onto a canvas `scale` times its size, as a PNG blob. A data: URL of an SVG
// without external resources leaves the canvas untainted, so toBlob is allowed.
export async function svgToPng(svg, scale = 2) {
  const img = new Image();
  img.src = `data:image/svg+xml;charset=utf-8,${encodeURIComponent(svg)}`;
  await img.decode();
  const canvas = document.createElement('canvas');
  canvas.width = Math.round(img.naturalWidth * scale);
  canvas.height = Math.round(img.naturalHeight * scale);
  const ctx = canvas.getContext('2d');
  ctx.fillStyle = '#fff';
  ctx.fillRect(0, 0, canvas.width, canvas.height);
  ctx.drawImage(img, 0, 0, canvas.width, canvas.height);
  return new Promise((resolve, reject) => canvas.toBlob((b) => (b ? resolve(b) : reject(new Error('the PNG could not be made'))), 'image/png'));
}

// describe() -> {model, prefix, title}: read on each click, so the file has the plot as it is
// then (a live run's latest rows, a zoomed range, another figure picked). name: the plot's name
// for the buttons' accessible labels ("Download Ball position as SVG").
export function exportButtons(describe, name = 'the plot') {
  const run = async (ext) => {
    try {
      const { model, prefix, title } = describe();
      const svg = plotSvg(model);
      const name = fileName(prefix, title ?? model.title, ext);
      save(ext === 'svg' ? new Blob([svg], { type: 'image/svg+xml' }) : await svgToPng(svg), name);
    } catch (e) {
      toast(`Could not export the plot: ${e.message}`, 'error');
    }
  };
  const button = (ext) => h('button', { type: 'button', class: 'btn small export-btn', 'data-export': ext, title: `Download as ${ext.toUpperCase()}`, 'aria-label': `Download ${name} as ${ext.toUpperCase()}`, text: ext.toUpperCase(), onclick: () => run(ext) });
  return h('span', { class: 'plot-export' }, button('svg'), button('png'));
}

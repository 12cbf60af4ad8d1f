// The viewer's series colours, in the order plots use them. Its own module so the pages that only
// need the colours (the gallery's SVG plots) do not load uPlot with plots.js.
export const PALETTE = ['#1c7ed6', '#e8590c', '#2f9e44', '#ae3ec9', '#f59f00', '#0c8599', '#d6336c', '#5c940d', '#495057', '#3b5bdb'];

// Render a MyST site (served as JSON by `myst build --html` at CONTENT_CDN) into static
// HTML pages in BUILD_DIRECTORY. MyST has already parsed every page, numbered it and run
// KaTeX; this file lays out the pages, renders the notebook outputs and copies the files
// they reference. Every URL it writes is relative, so the site works from any base URL
// (GitHub Pages) and from file://.
import fs from 'node:fs';
import path from 'node:path';
import { createRequire } from 'node:module';
import MarkdownIt from 'markdown-it';
import { mystToHtml } from 'myst-to-html';

const require = createRequire(import.meta.url);
const cdn = process.env.CONTENT_CDN;
const out = process.env.BUILD_DIRECTORY;
if (!cdn || !out) throw new Error('render.mjs runs under `myst build --html` (CONTENT_CDN, BUILD_DIRECTORY)');

const markdown = new MarkdownIt({ html: true });
const assets = new Set();

async function fetchJson(url) {
  const response = await fetch(`${cdn}${url}`);
  if (!response.ok) throw new Error(`${url}: HTTP ${response.status}`);
  return response.json();
}

function escape(text) {
  return String(text).replace(/&/g, '&amp;').replace(/</g, '&lt;').replace(/>/g, '&gt;').replace(/"/g, '&quot;');
}

function stripAnsi(text) {
  return String(text).replace(/\u001b\[[0-9;]*[A-Za-z]/g, '');
}

// A file MyST serves from its public folder ("/abc.png"): copied beside the pages, linked relatively.
function asset(url) {
  if (!url || !url.startsWith('/') || url.startsWith('//')) return url;
  const name = url.replace(/^\/+/, '');
  assets.add(name);
  return name;
}

const raw = (value) => ({ type: 'raw', value });

function renderOutput(data) {
  if (data.output_type === 'stream') {
    return `<pre class="output stream ${escape(data.name)}">${escape(stripAnsi(data.text))}</pre>`;
  }
  if (data.output_type === 'error') {
    const trace = (data.traceback ?? [`${data.ename}: ${data.evalue}`]).map(stripAnsi).join('\n');
    return `<pre class="output error">${escape(trace)}</pre>`;
  }
  const bundle = data.data ?? {};
  const content = (mime) => bundle[mime]?.content ?? '';
  for (const mime of ['image/png', 'image/jpeg', 'image/gif', 'image/svg+xml']) {
    if (bundle[mime]) {
      const alt = escape(content('text/plain'));
      return `<div class="output image"><img src="${escape(asset(bundle[mime].path))}" alt="${alt}"></div>`;
    }
  }
  if (bundle['text/html']) return `<div class="output html">${content('text/html')}</div>`;
  if (bundle['text/markdown']) return `<div class="output markdown">${markdown.render(content('text/markdown'))}</div>`;
  if (bundle['application/vnd.jupyter.widget-view+json']) {
    return '<p class="output widget">(a live widget: open the notebook in JupyterLab to use it)</p>';
  }
  if (bundle['text/plain']) return `<pre class="output text">${escape(stripAnsi(content('text/plain')))}</pre>`;
  return '';
}

const handlers = {
  outputs: (h, node) => h(node, 'div', { class: 'outputs' }, node.children.map(
    (child) => raw(child.jupyter_data ? renderOutput(child.jupyter_data) : ''))),
  output: (h, node) => raw(node.jupyter_data ? renderOutput(node.jupyter_data) : ''),
  math: (h, node) => raw(`<div class="math-display"${node.identifier ? ` id="${escape(node.identifier)}"` : ''}>${node.html ?? escape(node.value)}</div>`),
  inlineMath: (h, node) => raw(node.html ?? `<code>${escape(node.value)}</code>`),
};

// Links MyST resolved to another page ("/the-shader#goals") point at that page's file.
function relink(tree, slugs) {
  const visit = (node) => {
    if (node.type === 'link' || node.type === 'crossReference') {
      const match = /^\/([^#/?]+)(#.*)?$/.exec(node.url ?? '');
      if (match && slugs.has(match[1])) node.url = `${match[1]}.html${match[2] ?? ''}`;
    }
    if (node.type === 'image') node.url = asset(node.url);
    if (node.type === 'code' && node.visibility === 'remove') node.type = 'comment';
    (node.children ?? []).forEach(visit);
  };
  visit(tree);
}

// Code cells hidden in JupyterLab (source_hidden, e.g. solutions) stay folded on the page.
function foldHidden(tree) {
  const visit = (node) => {
    (node.children ?? []).forEach((child, index) => {
      if (child.type === 'code' && child.visibility === 'hide') {
        node.children[index] = { type: 'details', children: [
          { type: 'summary', children: [{ type: 'text', value: 'show the code' }] }, { ...child, visibility: 'show' }] };
      } else visit(child);
    });
  };
  visit(tree);
}

function layout({ title, siteTitle, nav, slug, body, previous, next }) {
  const links = nav.map((page) => `<li${page.slug === slug ? ' class="current"' : ''}><a href="${page.slug}.html">${escape(page.title)}</a></li>`).join('\n');
  const pager = [previous && `<a class="previous" href="${previous.slug}.html">← ${escape(previous.title)}</a>`,
    next && `<a class="next" href="${next.slug}.html">${escape(next.title)} →</a>`].filter(Boolean).join('');
  return `<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>${escape(title)} · ${escape(siteTitle)}</title>
<link rel="stylesheet" href="katex/katex.min.css">
<link rel="stylesheet" href="site.css">
</head>
<body>
<nav class="sidebar"><p class="site-title"><a href="index.html">${escape(siteTitle)}</a></p><ul>
${links}
</ul></nav>
<main>
<article>
<h1 class="title">${escape(title)}</h1>
${body}
</article>
<footer class="pager">${pager}</footer>
</main>
</body>
</html>
`;
}

const config = await fetchJson('/config.json');
const project = config.projects[0];
const index = { slug: project.index, title: project.title };
const pages = [index, ...project.pages.filter((page) => page.slug)];
const slugs = new Set(pages.map((page) => page.slug));
fs.mkdirSync(out, { recursive: true });
for (const [number, page] of pages.entries()) {
  const data = await fetchJson(`/content/${page.slug}.json`);
  relink(data.mdast, slugs);
  foldHidden(data.mdast);
  const body = mystToHtml(data.mdast, { hast: { handlers, allowDangerousHtml: true }, stringifyHtml: { allowDangerousHtml: true } });
  const title = data.frontmatter?.title ?? page.title;
  const html = layout({ title, siteTitle: project.title, nav: pages.slice(1), slug: page.slug, body,
    previous: pages[number - 1], next: pages[number + 1] });
  fs.writeFileSync(path.join(out, `${page.slug}.html`), html);
}
for (const name of assets) {
  const response = await fetch(`${cdn}/${name}`);
  if (!response.ok) throw new Error(`/${name}: HTTP ${response.status}`);
  fs.mkdirSync(path.dirname(path.join(out, name)), { recursive: true });
  fs.writeFileSync(path.join(out, name), Buffer.from(await response.arrayBuffer()));
}
const katex = path.dirname(require.resolve('katex/dist/katex.min.css'));
fs.cpSync(katex, path.join(out, 'katex'), { recursive: true, filter: (src) => !/\.(js|mjs)$/.test(src) || fs.statSync(src).isDirectory() });
fs.copyFileSync(new URL('site.css', import.meta.url), path.join(out, 'site.css'));
console.log(`rendered ${pages.length} pages and ${assets.size} files into ${out}`);

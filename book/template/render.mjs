// Render a MyST site (served as JSON by `myst build --html` at CONTENT_CDN) into static
// HTML pages in BUILD_DIRECTORY. MyST has already parsed every page, numbered it and run
// KaTeX; this file lays out the pages (a sidebar with the table of contents, the page's
// sections and a search box; previous and next links), renders the notebook outputs,
// highlights Python and GLSL code with highlight.js, builds the search index with MiniSearch
// and copies the files the pages reference. Every URL it writes is relative, so the site
// works from any base URL (GitHub Pages) and from file://.
import fs from 'node:fs';
import path from 'node:path';
import { createRequire } from 'node:module';
import hljs from 'highlight.js/lib/core';
import glsl from 'highlight.js/lib/languages/glsl';
import python from 'highlight.js/lib/languages/python';
import MarkdownIt from 'markdown-it';
import MiniSearch from 'minisearch';
import { mystToHtml } from 'myst-to-html';
import './site/search-terms.js';

const require = createRequire(import.meta.url);
const cdn = process.env.CONTENT_CDN;
const out = process.env.BUILD_DIRECTORY;
if (!cdn || !out) throw new Error('render.mjs runs under `myst build --html` (CONTENT_CDN, BUILD_DIRECTORY)');

// The course's code: Python cells and GLSL shaders (```glsl in notebook 05's Markdown outputs).
hljs.registerLanguage('python', python);
hljs.registerLanguage('glsl', glsl);

// A code block highlighted at build time (highlight.js's <span class="hljs-...">, styled by
// highlight.css); a block without a language, or in another one, stays plain escaped text.
function codeBlock(code, lang, id) {
  const known = Boolean(lang && hljs.getLanguage(lang));
  const inner = known ? hljs.highlight(code, { language: lang, ignoreIllegals: true }).value : escape(code);
  return `<pre${id ? ` id="${escape(id)}"` : ''}><code class="hljs${known ? ` language-${lang}` : ''}">${inner}</code></pre>`;
}

const markdown = new MarkdownIt({ html: true, highlight: (code, lang) => codeBlock(code.replace(/\n$/, ''), lang) });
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
  code: (h, node) => raw(codeBlock(node.value ?? '', node.lang, node.identifier)),
  foldedCode: (h, { label, children: [code] }) => raw(
    `<details><summary>${escape(label)}</summary>${codeBlock(code.value ?? '', code.lang, code.identifier)}</details>`),
  headingAnchor: (h, node) => raw(`<a class="anchor" href="#${escape(node.id)}" aria-label="Link to this section">#</a>`),
  // The book has no bibliography, so an "@name" MyST read as a citation is a name (a licence's author): kept as written.
  cite: (h, node) => raw(`@${escape(node.label)}`),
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

// "notebook 06" (and each number of "notebooks 04 and 05") in the prose become links to those
// chapters' pages, found by the number their titles start with ("06 · Keyframe animation"), and
// `docs/NAME.md` to the page NAME; not in headings, links or code blocks, and not to the page itself.
const MENTION = /\b([Nn]otebooks? )(\d\d(?:(?:, | and | or )\d\d)*)\b/g;
function linkMentions(tree, chapters, slugs, slug) {
  const split = (value) => {
    const parts = [];
    let at = 0;
    for (const match of value.matchAll(MENTION)) {
      for (const number of match[2].matchAll(/\d\d/g)) {
        const target = chapters.get(number[0]);
        const end = match.index + match[1].length + number.index + 2;
        const start = number.index === 0 ? match.index : end - 2;  // the first link takes "notebook " too
        if (!target || target === slug) continue;
        parts.push({ type: 'text', value: value.slice(at, start) },
          { type: 'link', url: `${target}.html`, children: [{ type: 'text', value: value.slice(start, end) }] });
        at = end;
      }
    }
    return parts.length ? [...parts, { type: 'text', value: value.slice(at) }] : null;
  };
  const doc = (node) => {
    const name = /^docs\/([a-z_-]+)\.md$/.exec(node.value ?? '')?.[1];
    return name && slugs.has(name) && name !== slug ? [{ type: 'link', url: `${name}.html`, children: [node] }] : null;
  };
  const visit = (node) => {
    if (['heading', 'link', 'crossReference', 'code', 'inlineCode'].includes(node.type) || !node.children) return;
    node.children = node.children.flatMap((child) =>
      (child.type === 'text' && split(child.value)) || (child.type === 'inlineCode' && doc(child)) || [child]);
    node.children.forEach(visit);
  };
  visit(tree);
}

// Code cells folded in JupyterLab (the cell's jupyter.source_hidden, which MyST passes on as the
// block's data but does not act on; or MyST's hide-input tag) stay folded on the page, the
// course's solutions as "show the solution". (myst-to-html's own details drop their children.)
function foldHidden(tree) {
  const visit = (node) => {
    const folded = node.type === 'block' && node.data?.jupyter?.source_hidden === true;
    const label = (node.data?.tags ?? []).includes('solution') ? 'show the solution' : 'show the code';
    (node.children ?? []).forEach((child, index) => {
      if (child.type === 'code' && (child.visibility === 'hide' || folded)) {
        node.children[index] = { type: 'foldedCode', label, children: [{ ...child, visibility: 'show' }] };
      } else visit(child);
    });
  };
  visit(tree);
}

// Every heading with an id ends in a "#" link to itself, to copy a section's address from.
function anchorHeadings(tree) {
  const visit = (node) => {
    if (node.type === 'heading' && node.identifier) node.children = [...node.children, { type: 'headingAnchor', id: node.identifier }];
    else (node.children ?? []).forEach(visit);
  };
  visit(tree);
}

// The sidebar: the table of contents (captions for the toc's groups), the current page's
// sections under its entry, and the search box whose results (site/search.js) replace it.
function sidebar(nav, slug, sections) {
  const items = nav.map((entry) => {
    if (!entry.slug) return `<li class="caption">${escape(entry.title)}</li>`;
    if (entry.slug !== slug) return `<li><a href="${entry.slug}.html">${escape(entry.title)}</a></li>`;
    const inner = sections.length ? `<ul class="sections">${sections.map((section) =>
      `<li class="depth-${section.depth}"><a href="#${escape(section.id)}">${section.html}</a></li>`).join('')}</ul>` : '';
    return `<li class="current"><a href="${entry.slug}.html" aria-current="page">${escape(entry.title)}</a>${inner}</li>`;
  }).join('\n');
  return `<input id="search" type="search" placeholder="Search the book ( / )" aria-label="Search the book" autocomplete="off">
<ol id="search-results" hidden></ol>
<ul id="toc">
${items}
</ul>`;
}

function layout({ title, siteTitle, nav, slug, sections, body, previous, next }) {
  const pager = [previous && `<a class="previous" href="${previous.slug}.html" rel="prev">← ${escape(previous.title)}</a>`,
    next && `<a class="next" href="${next.slug}.html" rel="next">${escape(next.title)} →</a>`].filter(Boolean).join('');
  return `<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>${escape(title)} · ${escape(siteTitle)}</title>
<link rel="stylesheet" href="katex/katex.min.css">
<link rel="stylesheet" href="highlight.css">
<link rel="stylesheet" href="site.css">
</head>
<body>
<nav class="sidebar"><p class="site-title"><a href="index.html">${escape(siteTitle)}</a></p>
${sidebar(nav, slug, sections)}
</nav>
<main>
<a class="to-contents" href="#search">Contents and search ↓</a>
<article>
<h1 class="title">${escape(title)}</h1>
${body}
</article>
<footer class="pager">${pager}</footer>
</main>
<script src="minisearch.js"></script>
<script src="search-terms.js"></script>
<script src="search.js"></script>
<script src="sidebar.js"></script>
</body>
</html>
`;
}

// Inline math as searchable words: "q\,(0,\mathbf v)\,q^*" becomes "q (0,v) q^*" and
// "\cos(\theta/2)" "cos (theta /2)": layout commands dropped, the others kept by name.
const LAYOUT = /^(math[a-z]*|operatorname|[dt]?frac|left|right|[bB]ig+[lr]?|text|q?quad|displaystyle)$/;
function plainMath(tex) {
  return tex.replace(/\\[,;:! ]/g, ' ').replace(/\\([a-zA-Z]+)\s*/g, (_, name) => (LAYOUT.test(name) ? '' : `${name} `))
    .replace(/[{}]/g, '').replace(/\s+/g, ' ').trim();
}

// A node's text for the index, with its inline math as plainMath; display math and outputs left out.
function plainText(node) {
  if (node.type === 'inlineMath') return plainMath(node.value ?? '');
  if (node.type === 'cite') return `@${node.label}`;
  if (node.type === 'outputs' || node.type === 'math' || node.type === 'comment') return '';
  return (node.value ?? '') + (node.children ?? []).map(plainText).join('');
}

// A heading's content as HTML for the sidebar: its text escaped, its inline math as MyST's KaTeX.
function headingHtml(node) {
  if (node.type === 'inlineMath') return node.html ?? escape(node.value ?? '');
  if (node.type === 'text' || node.type === 'inlineCode') return escape(node.value ?? '');
  return (node.children ?? []).map(headingHtml).join('');
}

// The page's text for the search index, one document per section (a heading up to the next
// one of depth 3 or less): prose, inline code, inline math and code cells; not outputs or display math.
function searchDocuments(tree, slug, title) {
  const documents = [];
  let current = null;
  const start = (heading, id) => {
    current = { id: `${slug}#${id ?? ''}`, url: `${slug}.html${id ? `#${id}` : ''}`, title, heading, parts: [] };
    documents.push(current);
  };
  const visit = (node) => {
    if (node.type === 'heading' && node.depth <= 3) start(plainText(node), node.identifier);
    else if (['text', 'inlineCode', 'code', 'inlineMath', 'cite'].includes(node.type)) current.parts.push(plainText(node));
    else if (!['outputs', 'math', 'comment'].includes(node.type)) (node.children ?? []).forEach(visit);
  };
  start(title, null);
  visit(tree);
  return documents.map(({ parts, ...document }) => ({ ...document, text: parts.join(' ').replace(/\s+/g, ' ').trim() }))
    .filter((document) => document.text || document.heading !== title);
}

// The page's sections for the sidebar: its headings of depth 2 and 3, the shallowest as depth 1.
function sections(tree) {
  const found = [];
  const visit = (node) => {
    if (node.type === 'heading' && node.depth <= 3 && node.identifier) {
      found.push({ id: node.identifier, html: headingHtml(node), depth: node.depth });
    }
    (node.children ?? []).forEach(visit);
  };
  visit(tree);
  const shallowest = Math.min(...found.map((section) => section.depth));
  return found.map((section) => ({ ...section, depth: section.depth - shallowest + 1 }));
}

const SEARCH_OPTIONS = {
  fields: ['title', 'heading', 'text'],
  storeFields: ['title', 'heading', 'url', 'text'],
  searchOptions: { boost: { title: 3, heading: 2 }, prefix: true, fuzzy: 0.2, combineWith: 'AND' },
};

const config = await fetchJson('/config.json');
const project = config.projects[0];
const index = { slug: project.index, title: project.title };
const pages = [index, ...project.pages.filter((page) => page.slug)];
const slugs = new Set(pages.map((page) => page.slug));
const chapters = new Map(pages.map((page) => [/^(\d\d) · /.exec(page.title)?.[1], page.slug]).filter(([number]) => number));
const search = new MiniSearch({ ...SEARCH_OPTIONS, processTerm: globalThis.skinlabSearchTerm });
fs.mkdirSync(out, { recursive: true });
for (const [number, page] of pages.entries()) {
  const data = await fetchJson(`/content/${page.slug}.json`);
  relink(data.mdast, slugs);
  linkMentions(data.mdast, chapters, slugs, page.slug);
  foldHidden(data.mdast);
  const title = data.frontmatter?.title ?? page.title;
  search.addAll(searchDocuments(data.mdast, page.slug, title));
  const pageSections = page === index ? [] : sections(data.mdast);
  anchorHeadings(data.mdast);
  const body = mystToHtml(data.mdast, { hast: { handlers, allowDangerousHtml: true }, stringifyHtml: { allowDangerousHtml: true } });
  const html = layout({ title, siteTitle: project.title, nav: project.pages, slug: page.slug,
    sections: pageSections, body, previous: pages[number - 1], next: pages[number + 1] });
  fs.writeFileSync(path.join(out, `${page.slug}.html`), html);
}
fs.writeFileSync(path.join(out, 'search-index.js'),
  `window.skinlabSearch = ${JSON.stringify({ options: SEARCH_OPTIONS, index: search.toJSON() })};\n`);
for (const name of assets) {
  const response = await fetch(`${cdn}/${name}`);
  if (!response.ok) throw new Error(`/${name}: HTTP ${response.status}`);
  fs.mkdirSync(path.dirname(path.join(out, name)), { recursive: true });
  fs.writeFileSync(path.join(out, name), Buffer.from(await response.arrayBuffer()));
}
const katex = path.dirname(require.resolve('katex/dist/katex.min.css'));
fs.cpSync(katex, path.join(out, 'katex'), { recursive: true, filter: (src) => !/\.(js|mjs)$/.test(src) || fs.statSync(src).isDirectory() });
fs.copyFileSync(require.resolve('highlight.js/styles/github.css'), path.join(out, 'highlight.css'));
// MiniSearch's browser build (window.MiniSearch) beside its CommonJS entry point; the package exports neither path.
const minisearchUmd = path.resolve(path.dirname(require.resolve('minisearch')), '..', 'umd', 'index.js');
fs.copyFileSync(minisearchUmd, path.join(out, 'minisearch.js'));
for (const name of fs.readdirSync(new URL('site/', import.meta.url))) {
  fs.copyFileSync(new URL(`site/${name}`, import.meta.url), path.join(out, name));
}
console.log(`rendered ${pages.length} pages, ${search.documentCount} search sections and ${assets.size} files into ${out}`);

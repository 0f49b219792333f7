// Full-text search over the book, in the page: the index (search-index.js, built by render.mjs
// with MiniSearch) loads the first time the search box is used, and the results replace the
// table of contents while there is a query. A classic script, so it also runs from file://.
(function () {
  const input = document.getElementById('search');
  const results = document.getElementById('search-results');
  const toc = document.getElementById('toc');
  let engine = null;
  let loading = null;

  function load() {
    loading = loading || new Promise((resolve, reject) => {
      const script = document.createElement('script');
      script.src = 'search-index.js';
      script.onload = resolve;
      script.onerror = () => reject(new Error('search-index.js did not load'));
      document.head.appendChild(script);
    }).then(() => {
      const { options, index } = window.skinlabSearch;
      engine = MiniSearch.loadJS(index, { ...options, processTerm: window.skinlabSearchTerm });
    });
    return loading;
  }

  // The text folded as the index folds it, with each folded character's place in the original.
  function fold(text) {
    let folded = '';
    const origin = [];
    for (let i = 0; i < text.length; i += 1) {
      const piece = window.skinlabSearchTerm(text[i]);
      folded += piece;
      for (let k = 0; k < piece.length; k += 1) origin.push(i);
    }
    origin.push(text.length);
    return { folded, origin };
  }

  function escape(text) {
    return text.replace(/&/g, '&amp;').replace(/</g, '&lt;').replace(/>/g, '&gt;');
  }

  // About 160 characters around the first matched term, every matched term marked.
  function snippet(text, terms) {
    const { folded, origin } = fold(text);
    const hits = [];
    for (const term of terms) {
      for (let at = folded.indexOf(term); at !== -1; at = folded.indexOf(term, at + term.length)) {
        hits.push([origin[at], origin[at + term.length]]);
      }
    }
    hits.sort((a, b) => a[0] - b[0]);
    const start = Math.max(0, (hits.length ? hits[0][0] : 0) - 50);
    const end = Math.min(text.length, start + 160);
    let html = start > 0 ? '… ' : '';
    let at = start;
    for (const [from, to] of hits) {
      if (from < at || to > end) continue;
      html += escape(text.slice(at, from)) + '<mark>' + escape(text.slice(from, to)) + '</mark>';
      at = to;
    }
    return html + escape(text.slice(at, end)) + (end < text.length ? ' …' : '');
  }

  function show(query) {
    const found = engine.search(query).slice(0, 15);
    if (!found.length) {
      results.innerHTML = '<li class="none">No page has all of these words.</li>';
      return;
    }
    results.innerHTML = found.map((hit) => {
      const where = hit.heading && hit.heading !== hit.title ? ` <span class="heading">› ${escape(hit.heading)}</span>` : '';
      return `<li><a href="${hit.url}"><span class="page">${escape(hit.title)}</span>${where}` +
        `<span class="snippet">${snippet(hit.text, hit.terms)}</span></a></li>`;
    }).join('');
  }

  function update() {
    const query = input.value.trim();
    const searching = query.length > 0;
    results.hidden = !searching;
    toc.hidden = searching;
    if (!searching) return;
    load().then(() => { if (input.value.trim() === query) show(query); },
      (error) => { results.innerHTML = `<li class="none">${escape(error.message)}</li>`; });
  }

  input.addEventListener('focus', () => { load().catch(() => {}); });
  input.addEventListener('input', update);
  input.addEventListener('keydown', (event) => {
    if (event.key === 'Enter') {
      const first = results.querySelector('a');
      if (first) window.location.href = first.href;
    } else if (event.key === 'Escape') {
      input.value = '';
      update();
    }
  });
  // Up and down walk the results (and back to the box); Enter on one follows its link.
  document.addEventListener('keydown', (event) => {
    if (event.key !== 'ArrowDown' && event.key !== 'ArrowUp') return;
    const links = [input, ...results.querySelectorAll('a')];
    const at = links.indexOf(document.activeElement);
    if (at === -1 || results.hidden) return;
    event.preventDefault();
    links[Math.max(0, Math.min(links.length - 1, at + (event.key === 'ArrowDown' ? 1 : -1)))].focus();
  });
  document.addEventListener('keydown', (event) => {
    if (event.key === '/' && document.activeElement !== input) {
      event.preventDefault();
      input.focus();
    }
  });
  update();
})();

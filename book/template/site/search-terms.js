// One search term as the index stores it and a query looks it up: lower case, accents dropped
// (so "kvaternion" finds the glossary's "kvaternión"). Loaded by the pages as a classic script
// and imported by render.mjs when it builds the index, so both sides agree.
globalThis.skinlabSearchTerm = (term) => term.normalize('NFD').replace(/\p{M}/gu, '').toLowerCase();

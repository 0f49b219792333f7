# skinlab's own MyST site template, so that `make book` builds offline: mystmd's default
# book-theme is downloaded from the web at build time. With `build.render` set, mystmd
# (Jupyter Book 2) starts only its content server and runs this command, which writes the
# static pages into BUILD_DIRECTORY from the JSON served at CONTENT_CDN.
myst: v1
kind: site
title: skinlab book (offline static HTML)
description: Static pages from MyST's page JSON, rendered with myst-to-html; no theme download.
build:
  render: node render.mjs

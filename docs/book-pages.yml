# An example GitHub Actions workflow that builds the book (`make book`) and publishes it on
# GitHub Pages. It is kept here, not in .github/workflows, because skinlab's own CI is
# .ci/run. To use it on your copy of the repository on GitHub:
#   1. copy this file to .github/workflows/book.yml and push it;
#   2. under Settings -> Pages -> Build and deployment, choose "GitHub Actions" as the source.
# Every push to main then rebuilds the site at https://OWNER.github.io/REPOSITORY/ (every link
# in the site is relative, so it works under that path). The build executes every notebook
# (about 5 minutes on two cores) and downloads nothing but the PyPI and npm packages that
# `make install` installs.
name: book

on:
  push:
    branches: [main]
  workflow_dispatch:

permissions:
  contents: read

concurrency:
  group: pages
  cancel-in-progress: false

jobs:
  build:
    runs-on: ubuntu-24.04
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"
      - name: OpenGL for the offscreen renderer (Mesa's software driver)
        run: sudo apt-get update && sudo apt-get install -y libegl1 libgl1 libegl-mesa0 libgl1-mesa-dri
      - name: Execute the notebooks and build the site into build/book/html
        run: make book
      - uses: actions/upload-pages-artifact@v3
        with:
          path: build/book/html

  deploy:
    needs: build
    runs-on: ubuntu-24.04
    permissions:
      pages: write
      id-token: write
    environment:
      name: github-pages
      url: ${{ steps.deployment.outputs.page_url }}
    steps:
      - id: deployment
        uses: actions/deploy-pages@v4

# The documentation site: the Markdown pages under docs/ and the API reference generated from
# the docstrings (mkdocstrings). Build: mkdocs build --strict (pip install -e ".[docs]").
site_name: granflow
docs_dir: docs
site_dir: build/site
strict: true
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          options:
            docstring_style: sphinx
            show_source: false

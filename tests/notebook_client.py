"""A notebook client for the tests, shared by tests/test_notebooks.py and the Binder check.

It also runs as a script inside another environment:
``python tests/notebook_client.py NOTEBOOK OUTPUT`` executes NOTEBOOK and writes OUTPUT.
"""

import sys
import time
from pathlib import Path
from queue import Empty

import nbformat
from nbclient import NotebookClient


class SlicedPollingClient(NotebookClient):
    """nbclient that polls the shell channel in 1 s slices.

    With ipykernel 7, a reply that has already arrived is sometimes only returned when the
    whole per-cell timeout expires (jupyter/nbclient#312, PR #311), which stalled a notebook
    with widgets for exactly 300 s. Re-polling in short slices up to the same deadline sees it.
    """

    async def async_start_new_kernel_client(self):
        client = await super().async_start_new_kernel_client()
        channel = client.shell_channel
        get_msg = channel.get_msg

        async def sliced_get_msg(timeout=None):
            deadline = None if timeout is None else time.monotonic() + timeout
            while True:
                remaining = 1.0 if deadline is None else min(1.0, max(0.0, deadline - time.monotonic()))
                try:
                    return await get_msg(timeout=remaining)
                except Empty:
                    if deadline is not None and time.monotonic() >= deadline:
                        raise

        channel.get_msg = sliced_get_msg
        return client


def main(notebook: str, output: str) -> None:
    """Execute ``notebook`` in its own folder with the ``python3`` kernel and save ``output``."""
    nb = nbformat.read(notebook, as_version=4)
    SlicedPollingClient(
        nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(Path(notebook).parent)}}
    ).execute()
    nbformat.write(nb, output)


if __name__ == "__main__":
    main(*sys.argv[1:])

// Keep the current page's entry (and the start of its sections) in view in the sidebar, which
// scrolls on its own: on a short screen the later chapters' entries start below its fold.
(function () {
  const sidebar = document.querySelector('.sidebar');
  const current = sidebar && sidebar.querySelector('li.current');
  if (!current || sidebar.scrollHeight <= sidebar.clientHeight) return;
  const top = current.offsetTop - sidebar.offsetTop;
  if (top + current.firstElementChild.offsetHeight > sidebar.scrollTop + sidebar.clientHeight) {
    sidebar.scrollTop = top - sidebar.clientHeight / 3;
  }
})();

<!--
  no-root-element: a file with nothing but this comment has no <scene>
  element. Error: no root element (malformed XML / empty scene file).
-->

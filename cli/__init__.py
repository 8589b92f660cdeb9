"""The click front end of spinmodel (installed as ``spinmodel.cli``)."""

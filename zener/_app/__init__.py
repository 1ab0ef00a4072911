"""Layer 5: the interactive faces (the explorer's web page), beside the command line."""

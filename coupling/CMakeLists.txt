# placeholder: owned by the coupling work

# placeholder: owned by the dem work

# placeholder until cosim tune writes it
{}

Plotly.newPlot(document.getElementById("front"), DATA.figure.data, DATA.figure.layout, CONFIG);
